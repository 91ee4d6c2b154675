"""Naive sensing for the benchmarks' baselines and the kernel's tests: every field read robot by robot.

Geometry by pymunk queries on the world's own shapes, curves by scipy, nothing shared with the compiled
kernel (``neatm/sim/sensors.py``) but the original's wall arithmetic (which is its own definition, in
float64 or, with ``sim.sensors.jbox2d_rotation``, in float32 with JBox2D's table, and the float32 curve): a
baseline built on it does the same work as the batched code, and ``tests/sim/test_sensor_reference.py``
checks that the readings agree under every SimConfig sensor switch.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pymunk
from scipy.stats import gamma

from neatm.sim import Morphology, SensorType, SimConfig
from neatm.sim.config import BottomResponse, FieldShape, Response, Sensing
from neatm.sim.sensors import JBOX2D_SKIN, jbox2d_columns, lut_rot, span32, wall_jbox2d, wall_original

_FAR = 1e3  # "infinite" lines for segment queries, metres


def _first_hit(shape, start, end) -> float:
    """Distance from ``start`` to the first point of ``shape`` on the segment to ``end`` (0 from inside)."""
    if shape.point_query(start).distance <= 0.0:
        return 0.0
    hit = shape.segment_query(start, end, 0.0)
    return math.inf if hit is None else hit.alpha * math.dist(start, end)


def exact_distance(shape, apex, axis: float, half: float, reach: float, triangle: bool) -> float:
    """Distance from the apex to the nearest point of ``shape`` inside the field (inf: none).

    For a convex shape that point is the shape's own nearest point when that lies in the field, else
    the first hit along one of the edges from the apex, else (triangle) its nearest point on the far edge.
    """
    ax, ay = apex
    point = shape.point_query(apex)
    if point.distance <= 0.0:
        return 0.0
    vx, vy = point.point.x - ax, point.point.y - ay
    along = vx * math.cos(axis) + vy * math.sin(axis)
    far = reach * math.cos(half) if triangle else math.inf
    if along >= math.cos(half) * math.hypot(vx, vy) - 1e-12 and along <= far:
        return point.distance if point.distance < reach else math.inf
    ends = [(ax + reach * math.cos(axis + a), ay + reach * math.sin(axis + a)) for a in (half, -half)]
    best = min(_first_hit(shape, apex, end) for end in ends)
    if triangle:
        centre = (ax + far * math.cos(axis), ay + far * math.sin(axis))
        wide = reach * math.sin(half)
        for end in ends:  # each half of the far edge, from its middle out
            t = _first_hit(shape, centre, end)
            if t <= wide + 1e-12:
                best = min(best, math.hypot(far, t))
    return best if best <= reach * (1 + 1e-9) else math.inf


def ray_distance(shape, apex, axis: float, half: float, reach: float) -> float:
    """The original's reading of a resource: the axis ray, else the left then the right edge ray to
    reach x (1, +-tan(half)) in the sensor's frame, the distance being the hit fraction x reach."""
    ax, ay = apex
    t = _first_hit(shape, apex, (ax + reach * math.cos(axis), ay + reach * math.sin(axis)))
    if t < math.inf:
        return t
    for side in (1.0, -1.0):
        end = (ax + reach * math.cos(axis + side * half) / math.cos(half),
               ay + reach * math.sin(axis + side * half) / math.cos(half))  # fmt: skip
        t = _first_hit(shape, apex, end)
        if t < math.inf:
            return t * math.cos(half)
    return math.inf


def circle_original(shape: pymunk.Circle, apex, axis: float, half: float) -> float:
    """The original's reading of a robot: |centre| - r with the centre between the edge lines (tested
    across the axis at the centre's axial distance); else where the edge line it straddles leaves it."""
    cx, cy = shape.body.position
    vx, vy = cx - apex[0], cy - apex[1]
    u = vx * math.cos(axis) + vy * math.sin(axis)
    w = -vx * math.sin(axis) + vy * math.cos(axis)
    edge, rad = math.tan(half) * u, shape.radius
    if edge < w - rad or -edge > w + rad:
        return math.inf
    if -edge <= w <= edge:
        return math.hypot(u, w) - rad
    side = -1.0 if w < -edge else 1.0
    direction = (math.cos(axis + side * half), math.sin(axis + side * half))
    # Along the whole edge line from far out toward the apex: its first hit is the far crossing.
    start = (apex[0] + _FAR * direction[0], apex[1] + _FAR * direction[1])
    end = (apex[0] - _FAR * direction[0], apex[1] - _FAR * direction[1])
    hit = shape.segment_query(start, end, 0.0)
    return math.dist(hit.point, apex)


_SIDE_INDEX: dict = {}


@functools.cache
def _sides(size: float) -> pymunk.Space:
    """A space holding only the arena's four sides, numbered as the kernel numbers them."""
    space = pymunk.Space()
    ends = [((0, 0), (0, size)), ((size, 0), (size, size)), ((0, 0), (size, 0)), ((0, size), (size, size))]
    for k, (a, b) in enumerate(ends):
        side = pymunk.Segment(space.static_body, a, b, 0.0)
        space.add(side)
        _SIDE_INDEX[side] = k
    return space


@functools.cache
def _outside(size: float) -> list[pymunk.Poly]:
    """The half-planes beyond the arena's four sides, as boxes 1 km deep, numbered as the kernel's."""
    deep = 1000.0
    boxes = [
        [(-deep, -deep), (0, -deep), (0, size + deep), (-deep, size + deep)],
        [(size, -deep), (size + deep, -deep), (size + deep, size + deep), (size, size + deep)],
        [(-deep, -deep), (size + deep, -deep), (size + deep, 0), (-deep, 0)],
        [(-deep, size), (size + deep, size), (size + deep, size + deep), (-deep, size + deep)],
    ]
    shapes = [pymunk.Poly(None, box) for box in boxes]
    for shape in shapes:
        shape.update(pymunk.Transform.identity())
    return shapes


def field_reading(
    space, apex, axis: float, half: float, reach: float, own, sim: SimConfig, before=None, jbox2d=None
) -> float:
    """The distance a field reports (inf: nothing), by pymunk queries, under ``sim``'s sensor switches.

    ``before``: (space, apex, axis, twin) of the world before the last step, which then decides what is in
    the field (``stale_contacts``); ``twin`` maps its shapes to this world's. ``jbox2d``: (x, y, heading,
    the sensor's jbox2d_columns) of the robot now, for the walls under ``jbox2d_rotation``: a side is in
    the field when within JBOX2D_SKIN of the triangle (a query polygon rounded by that radius).
    """
    ax, ay = apex
    member_space, (bx, by), member_axis, twin = before or (space, apex, axis, {})
    triangle = sim.sensors.sensor_field is FieldShape.triangle
    if triangle:
        outline = [(bx, by)] + [
            (bx + reach * math.cos(member_axis + a), by + reach * math.sin(member_axis + a))
            for a in (half, -half)
        ]
    else:  # a kite that covers the cone: the edges' tangents to the arc meet on the axis
        tip = reach / math.cos(half)
        outline = [(bx, by)] + [
            (bx + d * math.cos(member_axis + a), by + d * math.sin(member_axis + a))
            for d, a in ((reach, -half), (tip, 0.0), (reach, half))
        ]
    query = pymunk.Poly(None, outline)
    query.filter = own
    query.update(pymunk.Transform.identity())

    def member(shape) -> bool:
        return exact_distance(shape, (bx, by), member_axis, half, reach, triangle) < math.inf

    nearest = math.inf
    original_walls = sim.sensors.wall_sensing is Sensing.original
    sides_decide = original_walls or before is not None
    if sides_decide:  # the walls in a field are the arena's sides (thin segments), as the original's are
        sides = _sides(sim.arena.arena_size)
        wall_query = query
        if jbox2d is not None:
            wall_query = pymunk.Poly(None, outline, radius=JBOX2D_SKIN)
            wall_query.filter = own
            wall_query.update(pymunk.Transform.identity())
        for info in sides.shape_query(wall_query):
            if jbox2d is None and not member(info.shape):  # in the cone's kite only
                continue
            k = _SIDE_INDEX[info.shape]
            if jbox2d is not None:
                x, y, heading, columns = jbox2d
                qc, qs = lut_rot(np.float32(heading))
                size = sim.arena.arena_size
                d = float(wall_jbox2d(x, y, qc, qs, *columns, sim.arena.robot_radius, k, size))
            elif original_walls:
                d = wall_original(
                    ax, ay, math.cos(axis), math.sin(axis), math.tan(half), k, sim.arena.arena_size
                )
            else:  # measured now: the nearest point in the field of the outside beyond that side
                d = exact_distance(_outside(sim.arena.arena_size)[k], apex, axis, half, reach, triangle)
            nearest = min(nearest, d)
    for info in member_space.shape_query(query):
        if (sides_decide and isinstance(info.shape, pymunk.Segment)) or not member(info.shape):
            continue
        shape = twin.get(info.shape, info.shape)  # walls stand still: their own shapes serve
        if isinstance(shape, pymunk.Poly) and sim.sensors.resource_sensing is Sensing.original:
            d = ray_distance(shape, apex, axis, half, reach)
        elif isinstance(shape, pymunk.Circle) and sim.sensors.robot_sensing is Sensing.original:
            d = circle_original(shape, apex, axis, half)
        else:
            d = exact_distance(shape, apex, axis, half, reach, triangle)
        nearest = min(nearest, d)
    return nearest


def response(kind: Response, d: float, reach: float, blind: float) -> float:
    """A reading of distance ``d`` (inf: nothing seen, 0)."""
    if d == math.inf:
        return 0.0
    if kind is Response.linear:
        return 1.0 - max(d, blind) / reach
    if kind is Response.span:
        return 1.0 if d <= blind else 1.0 - (d - blind) / (reach - blind)
    return min(6.64 * gamma.pdf(d * 1000.0, 2.5, scale=2.0), 1.0)


def _area_gaps(pose, sim: SimConfig) -> tuple[float, float]:
    x, y, heading = pose
    px, py = (
        x + sim.sensors.bottom_offset * math.cos(heading),
        y + sim.sensors.bottom_offset * math.sin(heading),
    )
    return max(-px, px - sim.arena.arena_size, 0.0), max(-py, py - sim.arena.target_depth, 0.0)


def bottom_reading(pose, sim: SimConfig, before=None) -> float:
    """The bottom sensor of a robot at ``pose``; ``before``: its pose before the last step, which decides
    whether the area is in its field (stale_contacts)."""
    x, y, heading = pose
    if sim.sensors.bottom_response is BottomResponse.step:
        return 1.0 if y + sim.sensors.bottom_offset * math.sin(heading) <= sim.arena.target_depth else 0.0
    if math.hypot(*_area_gaps(before if before is not None else pose, sim)) > sim.sensors.bottom_radius:
        return 0.0  # the area is not in its field
    gx, gy = _area_gaps(pose, sim)
    return response(Response.gamma, (gx if gx > 0 else gy) + sim.sensors.bottom_height, 1.0, 0.0)


def isolate_robots(world) -> None:
    """Put each robot's shapes in a group of its own, so that a query from robot r skips its own body."""
    for r, body in enumerate(world.robots):
        for shape in body.shapes:
            shape.filter = pymunk.ShapeFilter(group=r + 1)


def twins(world_before, world) -> dict:
    """Each robot's and resource's shape in ``world_before`` -> the same body's shape in ``world``."""
    bodies = zip(world_before.robots + world_before.resources, world.robots + world.resources, strict=True)
    return {a: b for body_a, body_b in bodies for a, b in zip(body_a.shapes, body_b.shapes, strict=True)}


def pymunk_observe(space, poses, morphology: Morphology, sim: SimConfig, before=None) -> np.ndarray:
    """One world's observations, each field read by pymunk queries robot by robot.

    ``poses`` holds each robot's (x, y, heading) in its first three columns; the robots' shapes must
    have been put in their own groups by ``isolate_robots``. ``before``: (space, poses, twins) of the
    world before the last step, which decides what is in a field (``stale_contacts``).
    """
    obs = np.zeros((len(poses), morphology.n_inputs), dtype=np.float32)
    rim = sim.arena.robot_radius
    float32 = (
        sim.sensors.jbox2d_rotation and sim.sensors.wall_sensing is Sensing.original
        and sim.sensors.sensor_field is FieldShape.triangle
    )  # fmt: skip
    for shape in space.shapes:  # a body placed by hand (a weld's snap) has stale shape caches until a step
        shape.cache_bb()
    for r in range(len(poses)):
        x, y, heading = poses[r][:3]
        old = tuple(before[1][r][:3]) if before is not None else None
        obs[r, 0] = bottom_reading((x, y, heading), sim, old)
        own = pymunk.ShapeFilter(group=r + 1)
        for s, sensor in enumerate(morphology.sensors, start=1):
            ir = sensor.type is SensorType.IR
            reach = sim.sensors.ir_range if ir else sim.sensors.ultrasonic_range
            half = (sim.sensors.ir_fov if ir else sim.sensors.ultrasonic_fov) / 2
            blind = 0.0 if ir else sim.sensors.ultrasonic_blind
            kind = sim.sensors.ir_response if ir else sim.sensors.ultrasonic_response
            a = heading + sensor.bearing
            apex = (x + rim * math.cos(a), y + rim * math.sin(a))
            member = None
            if before is not None:
                b = old[2] + sensor.bearing
                old_apex = (old[0] + rim * math.cos(b), old[1] + rim * math.sin(b))
                member = (before[0], old_apex, b + sensor.orientation, before[2])
            jbox2d = None
            if float32:
                fov = sim.sensors.ir_fov if ir else sim.sensors.ultrasonic_fov
                jbox2d = (x, y, heading, jbox2d_columns(sensor.bearing, sensor.orientation, fov))
            nearest = field_reading(
                space, apex, a + sensor.orientation, half, reach, own, sim, member, jbox2d
            )
            if float32 and kind is Response.span and nearest < math.inf:
                obs[r, s] = span32(nearest, reach, blind)
            else:
                obs[r, s] = response(kind, nearest, reach, blind)
    return obs
