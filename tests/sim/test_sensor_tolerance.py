"""world=original's sensing against its reference (benchmarks/naive_sensing.py) under issue 21's contract:
every reading within 1e-6 of the reference's, and what is seen the same except objects within 1e-6 m of a
field's boundary (those may be seen or not). The scenes put one object at a drawn distance from an edge of
a field, so that the kernel's cheap rejections are tried where they would go wrong."""

import itertools
import math

import numpy as np
import pymunk
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from neatm.sim.sensors import JBOX2D_SKIN, jbox2d_columns, lut_rot, span32, wall_jbox2d

from ._sim_scenes import preset, scene
from .test_sensor_reference import SCENES, WIDE, naive, scatter

SIM = preset("original")
TOLERANCE = 1e-6  # per reading, and the band about a field's boundary where seen / not seen may differ
RIM = SIM.arena.robot_radius
ARENA = SIM.arena.arena_size


def fields(pose):
    """Each of WIDE's fields of a robot at ``pose``: (apex, axis, half field of view, range, sensor)."""
    x, y, heading = pose[:3]
    out = []
    for sensor in WIDE.sensors:
        ir = sensor.type.name == "IR"
        reach = SIM.sensors.ir_range if ir else SIM.sensors.ultrasonic_range
        half = (SIM.sensors.ir_fov if ir else SIM.sensors.ultrasonic_fov) / 2
        a = heading + sensor.bearing
        out.append(
            ((x + RIM * math.cos(a), y + RIM * math.sin(a)), a + sensor.orientation, half, reach, sensor)
        )
    return out


def corners(apex, axis, half, reach):
    """The triangle's corners, counter-clockwise: apex, right far corner, left far corner."""
    ax, ay = apex
    return [(ax, ay)] + [
        (ax + reach * math.cos(axis + a), ay + reach * math.sin(axis + a)) for a in (-half, half)
    ]


def shrunk(points, by):
    """The triangle with every side moved ``by`` inward (None if nothing is left)."""
    lines = []
    for (px, py), (qx, qy) in zip(points, points[1:] + points[:1], strict=True):
        length = math.hypot(qx - px, qy - py)
        nx, ny = -(qy - py) / length, (qx - px) / length  # inward for a counter-clockwise outline
        lines.append((nx, ny, nx * px + ny * py + by))  # inside: n . p >= c
    out = []
    for (n1x, n1y, c1), (n2x, n2y, c2) in zip(lines[-1:] + lines[:-1], lines, strict=True):
        det = n1x * n2y - n1y * n2x
        out.append(((c1 * n2y - c2 * n1y) / det, (n1x * c2 - n2x * c1) / det))
    area = sum(px * qy - qx * py for (px, py), (qx, qy) in zip(out, out[1:] + out[:1], strict=True))
    return out if area > 0.0 else None


def touching(space, outline, radius=0.0) -> set:
    """The shapes of ``space`` that overlap the polygon ``outline`` rounded by ``radius``."""
    if outline is None:
        return set()
    query = pymunk.Poly(None, outline, radius=radius)
    query.update(pymunk.Transform.identity())
    return {info.shape for info in space.shape_query(query)}


def membership(space, points, skin=0.0):
    """Which shapes of ``space`` are ``in`` the field (they meet it shrunk by the tolerance) and which
    are ``near`` (they meet it grown by the tolerance); ``skin``: the field is the triangle rounded by that
    much (the walls under jbox2d_rotation)."""
    if skin > 0.0:
        return touching(space, points, skin - TOLERANCE), touching(space, points, skin + TOLERANCE)
    return touching(space, shrunk(points, TOLERANCE)), touching(space, points, TOLERANCE)


def allowed_readings(before, now, r, s) -> tuple[list[float], bool]:
    """The readings the contract allows field s of robot r: the reference's rule at the current poses
    (``now``: world, poses) for every object in the field at the contact poses (``before``), with any
    choice of the objects near its boundary; and whether there were any."""
    (world_then, poses_then), (world_now, poses_now) = before, now
    apex_then, axis_then, half, reach, sensor = fields(poses_then[r])[s]
    apex, axis, _, _, _ = fields(poses_now[r])[s]
    points = corners(apex_then, axis_then, half, reach)
    seen, border = [], []
    inner, near = membership(world_then.space, points)
    kinds = (
        ("robot", world_then.robots, world_now.robots),
        ("resource", world_then.resources, world_now.resources),
    )
    for kind, bodies_then, bodies_now in kinds:
        for i, (body_then, body_now) in enumerate(zip(bodies_then, bodies_now, strict=True)):
            if kind == "robot" and i == r:
                continue
            member = next(iter(body_then.shapes))
            if member not in near:
                continue
            shape = next(iter(body_now.shapes))  # measured now
            if kind == "robot":
                d = naive.circle_original(shape, apex, axis, half)
            else:
                d = naive.ray_distance(shape, apex, axis, half, reach)
            (seen if member in inner else border).append(d)
    sides = naive._sides(ARENA)
    inner, near = membership(sides, points, JBOX2D_SKIN)
    x, y, heading = poses_now[r][:3]
    qc, qs = lut_rot(np.float32(heading))
    columns = jbox2d_columns(sensor.bearing, sensor.orientation, 2 * half)
    for side in sides.shapes:
        if side in near:
            d = float(wall_jbox2d(x, y, qc, qs, *columns, RIM, naive._SIDE_INDEX[side], ARENA))
            (seen if side in inner else border).append(d)
    blind = 0.0 if sensor.type.name == "IR" else SIM.sensors.ultrasonic_blind
    kind = SIM.sensors.ir_response if sensor.type.name == "IR" else SIM.sensors.ultrasonic_response
    readings = []
    for n in range(len(border) + 1):
        for chosen in itertools.combinations(border, n):
            d = min(seen + list(chosen), default=math.inf)
            span = kind.name == "span" and d < math.inf
            readings.append(span32(d, reach, blind) if span else naive.response(kind, d, reach, blind))
    return readings, bool(border)


#: An object placed off an edge of a field of robot 0 (0 the left edge line, 1 the far edge, 2 the right
#: edge line; where along it, see ``probe``; how far outside, negative inside) and what it is (a robot, or
#: a resource of size 0-2 and its angle).
PROBES = st.tuples(
    st.integers(0, len(WIDE.sensors) - 1), st.integers(0, 2), st.floats(0.02, 0.98),
    st.sampled_from([-1e-3, -1e-5, -2e-6, 0.0, 2e-6, 1e-5, 1e-3]) | st.floats(-2e-6, 2e-6),
    st.integers(-1, 2), st.floats(-math.pi, math.pi),
)  # fmt: skip


def probe(pose, field, edge, along, gap, size, angle):
    """The probe's pose: its nearest point ``gap`` outside the edge (``size`` -1: a robot, else a resource's
    size)."""
    apex, axis, half, reach, _ = fields(pose)[field]
    (px, py), (qx, qy) = [corners(apex, axis, half, reach)[i] for i in ((2, 0), (1, 2), (0, 1))[edge]]
    length = math.hypot(qx - px, qy - py)
    nx, ny = (qy - py) / length, -(qx - px) / length  # outward
    if edge != 1:  # on an edge line mostly near the apex (the IR curve reads nothing beyond 15 mm)
        along = along**4 if edge == 2 else 1.0 - along**4
    fx, fy = px + along * (qx - px), py + along * (qy - py)
    if size < 0:
        extent = RIM
    else:
        half_side = SIM.arena.resource_sides()[size] / 2
        extent = half_side * (
            abs(nx * math.cos(angle) + ny * math.sin(angle))
            + abs(-nx * math.sin(angle) + ny * math.cos(angle))
        )
    return (fx + nx * (extent + gap), fy + ny * (extent + gap), angle)


@settings(max_examples=30, deadline=None)
@given(*SCENES, PROBES, st.integers(0, 2**32 - 1))
def test_original_sensing_is_within_the_tolerance_of_its_reference(centre, robots, resources, where, seed):
    """Each reading of each robot after a step of random commands equals one the reference allows (what
    is in a field decided before the step, as world=original does); where no object is near a field's
    boundary, it is within 1e-6 of the reference's own reading."""
    robots, squares, sizes = scatter(centre, robots, resources)
    field, edge, along, gap, size, angle = where
    x, y, _ = placed = probe(robots[0], field, edge, along, gap, size, angle)
    margin = RIM if size < 0 else SIM.arena.resource_sides()[size]
    assume(margin < x < ARENA - margin and margin < y < ARENA - margin)
    if size < 0:
        robots = [*robots, list(placed)]
    else:
        order = sorted(range(len(squares) + 1), key=lambda i: -([*sizes, size][i]))
        squares, sizes = [[*squares, list(placed)][i] for i in order], [[*sizes, size][i] for i in order]
    batch = scene(robots, squares, sizes=sizes, sim=SIM, morphology=WIDE)
    before = scene(robots, squares, sizes=sizes, sim=SIM, morphology=WIDE)
    batch.act(np.random.default_rng(seed).uniform(-1, 1, (1, len(robots), 2)))
    batch.step()
    assume(not batch.done[0])
    kernel = batch.observe()[0]
    for world in (batch.worlds[0], before.worlds[0]):
        naive.isolate_robots(world)
    then = (before.worlds[0].space, before.robots[0], naive.twins(before.worlds[0], batch.worlds[0]))
    reference = naive.pymunk_observe(batch.worlds[0].space, batch.robots[0], WIDE, SIM, then)
    assert abs(kernel[:, 0] - reference[:, 0]).max() <= TOLERANCE  # the bottom sensor
    for r in range(len(robots)):
        for s in range(len(WIDE.sensors)):
            readings, border = allowed_readings(
                (before.worlds[0], before.robots[0]), (batch.worlds[0], batch.robots[0]), r, s
            )
            assert min(abs(kernel[r, 1 + s] - v) for v in readings) <= TOLERANCE, (r, s)
            if not border:
                assert abs(kernel[r, 1 + s] - reference[r, 1 + s]) <= TOLERANCE, (r, s)
