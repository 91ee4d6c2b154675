"""Sensor readings against hand-computed geometry, and against a brute-force sampling of the cone."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatm.sim import Morphology, Sensor, SensorType, SimConfig

from ._sim_scenes import scene

SIM = SimConfig()
US = Morphology((Sensor(SensorType.ULTRASONIC, 0.0),), name="us")
IR = Morphology((Sensor(SensorType.IR, 0.0),), name="ir")
FAR = [2.0, 18.0, 0.0]


def reading(robots, resources=(FAR,), sizes=(0,), morphology=US, robot=0):
    batch = scene(robots, list(resources), sizes=sizes, morphology=morphology)
    return batch.observe()[0, robot]


def test_wall_at_known_distance():
    # apex at x = 19.35 + 0.15 = 19.5, the wall's face at 20: 0.5 m
    assert reading([[19.35, 10.0, 0.0]])[1] == pytest.approx(1 - 0.5 / 4.0, abs=1e-6)
    assert reading([[19.6, 10.0, 0.0]], morphology=IR)[1] == pytest.approx(1 - 0.25 / 0.3, abs=1e-6)
    assert reading([[19.0, 10.0, 0.0]], morphology=IR)[1] == 0.0  # beyond the IR's 30 cm


def test_wall_seen_along_cone_edge():
    """Facing along the wall, 1 m from it: only the cone's edge ray reaches it, at 1 / sin(half)."""
    half = SIM.sensors.ultrasonic_fov / 2
    value = reading([[10.0, 18.85, 0.0]])[1]  # facing +x, the apex 1.15 m below the top wall
    assert value == pytest.approx(1 - (1.15 / math.sin(half)) / 4.0, abs=1e-6)


def test_resource_face():
    # square of 40 cm centred 2 m ahead: its near face is 2 - 0.2 - 0.15 from the apex
    value = reading([[5.0, 10.0, 0.0]], resources=[[7.0, 10.0, 0.3]])[1]
    corner_free = reading([[5.0, 10.0, 0.0]], resources=[[7.0, 10.0, 0.0]])[1]
    assert corner_free == pytest.approx(1 - 1.65 / 4.0, abs=1e-6)
    assert value > corner_free  # turned, its nearest corner comes closer


def robot_at(angle, dist, heading=0.0):
    """A second robot whose centre is ``dist`` from the first one's apex, ``angle`` off its axis."""
    ax, ay = 10.15, 10.0
    return [[10.0, 10.0, heading], [ax + dist * math.cos(angle), ay + dist * math.sin(angle), 0.0]]


def test_object_at_the_cone_edge():
    half = SIM.sensors.ultrasonic_fov / 2
    angle, dist = half + math.radians(3), 2.0
    # its centre is outside the cone, but its disc crosses the edge ray: first hit along that ray
    along, off = dist * math.cos(math.radians(3)), dist * math.sin(math.radians(3))
    expected = along - math.sqrt(0.15**2 - off**2)
    assert reading(robot_at(angle, dist))[1] == pytest.approx(1 - expected / 4.0, abs=1e-6)
    assert reading(robot_at(-angle, dist))[1] == pytest.approx(1 - expected / 4.0, abs=1e-6)


def test_object_just_outside_the_field():
    half = SIM.sensors.ultrasonic_fov / 2
    # perpendicular distance to the edge ray 2 sin(5 deg) = 0.174 > 0.15: not seen
    assert reading(robot_at(half + math.radians(5), 2.0))[1] == 0.0
    # just inside by its own nearest point
    assert reading(robot_at(half - 0.01, 2.0))[1] == pytest.approx(1 - 1.85 / 4.0, abs=1e-6)


def test_object_beyond_range():
    assert reading(robot_at(0.0, 4.2))[1] == 0.0
    assert reading(robot_at(0.0, 4.1))[1] == pytest.approx(1 - 3.95 / 4.0, abs=1e-6)


def test_ultrasonic_blind_zone():
    """Closer than 20 cm an object is detected but its distance is not: read as if at 20 cm."""
    blind = 1 - SIM.sensors.ultrasonic_blind / SIM.sensors.ultrasonic_range
    assert reading(robot_at(0.0, 0.25))[1] == pytest.approx(blind, abs=1e-6)  # 10 cm away
    assert reading(robot_at(0.0, 0.16))[1] == pytest.approx(blind, abs=1e-6)  # 1 cm away
    assert reading(robot_at(0.0, 0.45))[1] == pytest.approx(1 - 0.3 / 4.0, abs=1e-6)
    # IR has no blind zone
    assert reading(robot_at(0.0, 0.25), morphology=IR)[1] == pytest.approx(1 - 0.1 / 0.3, abs=1e-6)


def test_sensor_bearing_and_orientation():
    """A sensor on the left rim facing forward (orientation -90 deg) sees what is ahead of the left rim."""
    side_forward = Morphology((Sensor(SensorType.ULTRASONIC, math.pi / 2, -math.pi / 2),))
    robots = [[10.0, 10.0, 0.0], [11.0, 10.15, 0.0]]  # ahead of the left rim point (10, 10.15)
    assert reading(robots, morphology=side_forward)[1] == pytest.approx(1 - 0.85 / 4.0, abs=1e-6)
    behind = Morphology((Sensor(SensorType.ULTRASONIC, math.pi),))
    assert reading(robots, morphology=behind)[1] == 0.0


def test_bottom_sensor_and_padding():
    batch = scene([[10.0, 3.0, 0.0], [10.0, 6.0, 0.0]], [FAR], morphology=US)
    obs = batch.observe()
    assert obs.dtype == np.float32 and obs.shape == (1, 2, 2)
    assert obs[0, :, 0].tolist() == [1.0, 0.0]


def test_mixed_morphologies_pad_unused_columns():
    from neatm.sim import KHEPERA, WorldBatch, task_for

    batch = WorldBatch([KHEPERA, IR], [1, 2], task_for("exp1"))
    obs = batch.observe()
    assert obs.shape == (2, 20, KHEPERA.n_inputs)
    assert np.all(obs[1, :, 2:] == 0.0)
    assert np.all((obs >= 0) & (obs <= 1))


def sampled_distance(apex, axis, half, objects, rng_max):
    """Nearest sampled boundary point of any object inside the cone (brute force)."""
    best = np.inf
    for kind, data in objects:
        if kind == "circle":
            c, r = data
            t = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
            pts = np.stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)], axis=1)
        else:
            corners = np.asarray(data)
            u = np.linspace(0, 1, 1000, endpoint=False)[:, None]
            pts = np.concatenate([corners[i] + u * (corners[(i + 1) % 4] - corners[i]) for i in range(4)])
        v = pts - apex
        d = np.hypot(v[:, 0], v[:, 1])
        inside = v @ axis >= np.cos(half) * d
        if inside.any():
            best = min(best, d[inside].min())
    return best if best < rng_max else np.inf


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0, 2 * np.pi),
    st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(0, np.pi)), min_size=1, max_size=4),
    st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), max_size=3),
)
def test_exact_cone_matches_brute_force(heading, offsets, others):
    """Squares and other robots around one robot: its forward ultrasonic reads the sampled nearest point."""
    centre = np.array([10.0, 10.0])
    placed = [(centre, 0.15)]
    resources, robots = [], [[*centre, heading]]
    for kind, items in (("square", offsets), ("robot", others)):
        for item in items:
            p, size = centre + item[:2], (0.2 * math.sqrt(2) if kind == "square" else 0.15)
            if all(np.hypot(*(p - q)) > size + r + 0.01 for q, r in placed):  # no overlaps
                placed.append((p, size))
                if kind == "square":
                    resources.append([*p, item[2]])
                else:
                    robots.append([*p, 0.0])
    if not resources:
        return
    value = reading(robots, resources=resources, sizes=(0,) * len(resources))[1]
    apex = centre + 0.15 * np.array([math.cos(heading), math.sin(heading)])
    axis = np.array([math.cos(heading), math.sin(heading)])
    objects = [("circle", (np.array(r[:2]), 0.15)) for r in robots[1:]]
    for x, y, a in resources:
        c, s = math.cos(a), math.sin(a)
        local = [(-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2)]
        objects.append(("poly", [(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in local]))
    expected = sampled_distance(apex, axis, SIM.sensors.ultrasonic_fov / 2, objects, 4.0)
    expected = max(expected, SIM.sensors.ultrasonic_blind)  # the blind zone reads as 20 cm
    if np.isinf(expected):
        assert value < 0.01  # nothing, or a sliver between samples
    else:
        exact = (1 - value) * 4.0
        assert exact <= expected + 1e-6 and exact == pytest.approx(expected, abs=5e-3)


def test_khepera_original_morphology():
    """Facts sheet (c), "Khepera morphology": the original ran 6 inputs, [bottom, IR +40, IR -40, US 0,
    US +90, US -90]; the report's khepera adds the IR at 180 degrees."""
    from neatm.sim import KHEPERA, KHEPERA_ORIGINAL, get_morphology

    assert get_morphology("khepera-original") is KHEPERA_ORIGINAL and KHEPERA_ORIGINAL.n_inputs == 6
    kinds = [(s.type, round(math.degrees(s.bearing)), s.orientation) for s in KHEPERA_ORIGINAL.sensors]
    assert kinds == [
        (SensorType.IR, 40, 0.0), (SensorType.IR, -40, 0.0), (SensorType.ULTRASONIC, 0, 0.0),
        (SensorType.ULTRASONIC, 90, 0.0), (SensorType.ULTRASONIC, -90, 0.0),
    ]  # fmt: skip
    assert KHEPERA.n_inputs == 7 and set(KHEPERA_ORIGINAL.sensors) < set(KHEPERA.sensors)
