"""The compiled sensor kernel against the naive reference (benchmarks/naive_sensing.py: pymunk queries
robot by robot, scipy's Gamma pdf) under every field shape and reading rule (facts sheet section (c))."""

import importlib.util
import math
from pathlib import Path

import numpy as np
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from neatm.sim import KHEPERA, Morphology, Sensor, SensorType, SimConfig

from ._sim_scenes import preset, scene

_spec = importlib.util.spec_from_file_location(
    "naive_sensing", Path(__file__).resolve().parents[2] / "benchmarks" / "naive_sensing.py"
)
naive = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(naive)

#: Fields pointing every way, a wide ultrasonic one sideways from the rim, so that scenes reach walls.
WIDE = Morphology(
    (
        *KHEPERA.sensors,
        Sensor(SensorType.ULTRASONIC, 2.5, -0.7),
        Sensor(SensorType.IR, -2.0, 0.4),
    ),
    name="wide",
)
CONFIGS = {
    "today": SimConfig(),
    "report": preset("report"),
    "original": preset("original"),
    "triangle-exact": preset("report", sensors={"sensor_field": "triangle"}),
    "cone-original-rules": preset("original", sensors={"sensor_field": "cone"}),
    "today-fields-original-rules": SimConfig().replace(
        sensors={"resource_sensing": "original", "robot_sensing": "original", "wall_sensing": "original"}
    ),
}

poses = st.tuples(st.floats(-1.8, 1.8), st.floats(-1.8, 1.8), st.floats(-math.pi, math.pi))
#: A scene's centre, its robots' and its resources' offsets from it (see ``scatter``).
SCENES = (
    st.tuples(st.floats(0.4, 19.6), st.floats(0.4, 19.6)),
    st.lists(poses, min_size=2, max_size=7),
    st.lists(poses, min_size=1, max_size=5),
)


def scatter(centre, robots, resources):
    """Robots and resources (offsets from ``centre``) placed round it, kept in the arena: (robots,
    squares, sizes) for ``scene``. A small spread per object keeps hypothesis's favourite zeros from
    stacking robots exactly (an apex exactly on another robot's rim is a measure-zero tie that the two
    sides may break differently). The spread comes after the clip into the arena, so that two robots
    pushed against the same corner are not stacked there either."""
    c = np.array([*centre, 0.0])
    spread = np.array([0.0131, 0.0077, 0.0])
    steps = spread * np.arange(len(robots))[:, None]
    low, high = [0.16, 0.16, -math.pi], [19.84, 19.84, math.pi] - steps[-1]
    robots = np.clip(np.array(robots) + c, low, high) + steps
    steps = spread * np.arange(len(resources))[:, None]
    squares = np.clip(np.array(resources) + c, 0.3 + steps[-1], 19.7) - steps
    sizes = sorted(((i % 3) for i in range(len(squares))), reverse=True)
    return robots.tolist(), squares.tolist(), sizes


@settings(max_examples=40, deadline=None)
@given(
    st.sampled_from(sorted(CONFIGS)),
    *SCENES,
)
# Two robots pushed into the same corner (CI found it when the spread came before the clip and stacked them).
@example("report", (19.0, 1.0), [(1.0, -1.0, 0.0), (1.0, -1.0, -0.890625)], [(0.0, 0.0, 0.0)])
def test_kernel_matches_the_naive_reference(name, centre, robots, resources):
    """Robots and resources scattered round a point (overlaps and walls included): every reading of every
    robot equals the reference's, under today's fields, each preset and the mixed switches."""
    sim = CONFIGS[name]
    robots, squares, sizes = scatter(centre, robots, resources)
    batch = scene(robots, squares, sizes=sizes, sim=sim, morphology=WIDE)
    kernel = batch.observe()[0]
    naive.isolate_robots(batch.worlds[0])
    reference = naive.pymunk_observe(batch.worlds[0].space, batch.robots[0], WIDE, sim)
    np.testing.assert_allclose(kernel, reference, atol=2e-4)


STALE = {
    "original": CONFIGS["original"],
    "report-stale": preset("report", sensors={"stale_contacts": True}),
    "today-stale": SimConfig().replace(sensors={"stale_contacts": True}),
}


@settings(max_examples=20, deadline=None)
@given(
    st.sampled_from(sorted(STALE)),
    *SCENES,
    st.integers(0, 2**32 - 1),
)
def test_stale_contacts_match_the_naive_reference(name, centre, robots, resources, seed):
    """With stale_contacts, what is in a field is decided before the last step and measured after it,
    here by the kernel and by the reference reading the world as it was (an unstepped copy)."""
    sim = STALE[name]
    assert sim.sensors.stale_contacts
    robots, squares, sizes = scatter(centre, robots, resources)
    batch = scene(robots, squares, sizes=sizes, sim=sim, morphology=WIDE)
    before = scene(robots, squares, sizes=sizes, sim=sim, morphology=WIDE)
    batch.act(np.random.default_rng(seed).uniform(-1, 1, (1, len(robots), 2)))
    batch.step()
    assume(not batch.done[0])  # a finished world is not sensed (every resource collected at once)
    kernel = batch.observe()[0]
    for world in (batch.worlds[0], before.worlds[0]):
        naive.isolate_robots(world)
    then = (before.worlds[0].space, before.robots[0], naive.twins(before.worlds[0], batch.worlds[0]))
    reference = naive.pymunk_observe(batch.worlds[0].space, batch.robots[0], WIDE, sim, then)
    np.testing.assert_allclose(kernel, reference, atol=2e-4)
