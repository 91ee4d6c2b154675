"""Sensor calibration of the two worlds, conf/world/report.yaml and conf/world/original.yaml, against the
figures of the facts sheet (section (c) "Sensors").

Both presets share the original's ranges, fields of view and response curves; they differ in the field
shape (the report's exact cones, the original's triangles) and in how objects in a field are measured
(exact nearest points, or the original's three rays and its own circle and wall arithmetic)."""

import math

import numpy as np
import pytest

from neatm.sim import SimConfig
from neatm.sim.calibration import APEX, FAR, IR, US, ahead, reading
from neatm.sim.calibration import us_metres as us_distance

from ._sim_scenes import preset, scene

PRESETS = ["report", "original"]


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize(
    "gap, expected",  # facts sheet (c), "IR proximity": 0 mm -> 0, 1 -> 0.54, 2 -> 0.92, 3 -> 1.0, ...
    [(0.0, 0.0), (0.001, 0.54), (0.002, 0.92), (0.003, 1.0), (0.005, 0.81), (0.010, 0.19), (0.015, 0.03),
     (0.020, 0.004)],
)  # fmt: skip
def test_ir_curve(name, gap, expected):
    """The IR reads min(6.64 Gamma(2.5, 2) pdf at the gap in mm, 1), the same from a robot, a wall faced
    square-on and a resource: it responds only within about 1.5 cm and reads 0 at contact."""
    sim = preset(name)
    robot = reading(sim, [[10.0, 10.0, 0.0], [10.3 + gap, 10.0, 0.0]], morphology=IR)
    wall = reading(sim, [[19.85 - gap, 10.0, 0.0]], morphology=IR)
    resource = reading(sim, [[10.0, 10.0, 0.0]], [[10.35 + gap, 10.0, 0.0]], morphology=IR)
    for value in (robot, wall, resource):
        assert value == pytest.approx(expected, abs=0.005)
    assert sim.sensors.ir_range == 0.2 and sim.sensors.ir_fov == 0.2


@pytest.mark.parametrize("name", PRESETS)
def test_ultrasonic_curve(name):
    """Facts sheet (c), "Ultrasonic": 1.0 at or inside 20 cm, 1 - (d - 0.2) / 3.8 beyond, 0 for nothing."""
    sim = preset(name)
    for gap in (0.0, 0.1, 0.2):
        assert reading(sim, [[10.0, 10.0, 0.0], ahead(gap + 0.15)]) == pytest.approx(1.0)
    for gap in (0.3, 1.2, 3.0):
        expected = 1 - (gap - 0.2) / 3.8
        assert reading(sim, [[10.0, 10.0, 0.0], ahead(gap + 0.15)]) == pytest.approx(expected, abs=1e-6)
    assert reading(sim, [[10.0, 10.0, 0.0]]) == 0.0  # the right wall is 9.85 m away
    assert (sim.sensors.ultrasonic_range, sim.sensors.ultrasonic_fov) == (4.0, 1.22)


@pytest.mark.parametrize("name", PRESETS)
def test_bottom_sensor_looks_ahead(name):
    """Facts sheet (c), "Bottom sensor": 0.1425 m ahead of the centre, the IR curve at the distance to the
    area + 2.5 mm: ~1 over it, 0.43 at 5 mm outside, 0.08 at 10 mm, 0 beyond the 5 cm field."""
    sim = preset(name)
    south, north = -math.pi / 2, math.pi / 2
    # The centre is outside the area (y > 4) but the front is over it.
    assert reading(sim, [[10.0, 4.1, south]], column=0) == pytest.approx(1.0, abs=1e-4)
    assert reading(SimConfig(), [[10.0, 4.1, south]], column=0) == 0.0  # today's: the centre
    assert reading(sim, [[10.0, 3.9, north]], column=0) < 1e-6  # the centre in, the front 4.25 cm out
    edge = 4.0 + 0.1425
    for outside, expected in ((0.005, 0.43), (0.010, 0.08), (0.06, 0.0)):
        assert reading(sim, [[10.0, edge + outside, south]], column=0) == pytest.approx(expected, abs=0.005)


def test_triangle_reaches_less_far_than_the_cone():
    """Facts sheet (c), "Field geometry": the triangle's reach along the axis is range x cos(fov / 2),
    3.28 m for the ultrasonic; the report's cone reaches the full 4 m."""
    original, report = preset("original"), preset("report")
    assert 4.0 * math.cos(0.61) == pytest.approx(3.28, abs=0.005)
    beyond = [[10.0, 10.0, 0.0], ahead(3.35 + 0.15)]  # its near side 3.35 m ahead
    assert reading(original, beyond) == 0.0
    assert reading(report, beyond) == pytest.approx(1 - (3.35 - 0.2) / 3.8, abs=1e-6)
    within = [[10.0, 10.0, 0.0], ahead(3.2 + 0.15)]
    assert reading(original, within) == pytest.approx(reading(report, within), abs=1e-6)
    # Near a far corner (4 m out, 35 degrees off the axis) both fields meet again.
    corner = [[10.0, 10.0, 0.0], ahead(3.9 + 0.15, 0.58)]
    assert reading(original, corner) > 0.0 and reading(report, corner) > 0.0


def test_three_rays_miss_a_resource_between_them():
    """Facts sheet (c), "Distance computation": a resource in the 70-degree ultrasonic field that none of
    the three rays (axis, +-35 degrees) hits is not seen; the report's exact field sees it."""
    robots = [[10.0, 10.0, 0.0]]
    between = [ahead(2.0, math.radians(20))]  # a 40 cm square 2 m out, 20 degrees off the axis
    assert reading(preset("original"), robots, between) == 0.0
    # Its nearest corner is 1.747 m from the apex, inside the cone.
    assert us_distance(reading(preset("report"), robots, between), preset("report")) == pytest.approx(
        math.hypot(11.829 - APEX[0], 10.484 - APEX[1]), abs=2e-3
    )


def test_edge_ray_hits_read_nearer_by_cos_half_fov():
    """Facts sheet (c): an edge-ray hit reads as fraction x range, cos(fov / 2) = 0.82 of its distance."""
    half = 1.22 / 2
    # A 40 cm square turned to face the left edge ray, its near face 1.8 m along it; the axis ray misses.
    square = ahead(2.0, half)
    square[2] = half
    original, report = preset("original"), preset("report")
    assert us_distance(reading(report, [[10.0, 10.0, 0.0]], [square]), report) == pytest.approx(1.8, abs=1e-4)
    seen = us_distance(reading(original, [[10.0, 10.0, 0.0]], [square]), original)
    assert seen == pytest.approx(1.8 * math.cos(half), abs=1e-4)  # 1.475 m


def test_original_circle_rule_reads_the_far_crossing():
    """Facts sheet (c): a robot whose centre is outside the edge line is measured to where that line
    leaves it (the far crossing), not where it enters; here 0.215 m (its chord) too far."""
    half = 1.22 / 2
    other = ahead(2.0, half + math.radians(3))
    along, off = 2.0 * math.cos(math.radians(3)), 2.0 * math.sin(math.radians(3))
    chord = 2 * math.sqrt(0.15**2 - off**2)
    report, original = preset("report"), preset("original")
    exact = us_distance(reading(report, [[10.0, 10.0, 0.0], other]), report)
    assert exact == pytest.approx(along - chord / 2, abs=1e-4)
    assert us_distance(reading(original, [[10.0, 10.0, 0.0], other]), original) == pytest.approx(
        exact + chord, abs=1e-4
    )


def test_original_wall_arithmetic():
    """Facts sheet (c), "walls have their own line maths": square to the axis a wall reads its distance;
    at a slant the original measures to the wall's point at lateral offset tan(fov / 2) m, so the IR reads
    ~0 from a wall 2 mm ahead at 0.05 rad and the ultrasonic reads a wall 0.35 m ahead as 0.82 m."""
    original, report = preset("original"), preset("report")
    square = [[19.6, 10.0, 0.0]]  # the apex 0.25 m from the right wall
    assert us_distance(reading(original, square), original) == pytest.approx(0.25, abs=1e-6)
    slant = [[20 - 0.002 - 0.15 * math.cos(0.05), 10.0, 0.05]]
    assert reading(report, slant, morphology=IR) == pytest.approx(0.92, abs=0.01)
    assert reading(original, slant, morphology=IR) < 1e-6
    near = [[19.5, 10.0, 0.1]]  # the apex 0.351 m from the wall
    assert us_distance(reading(report, near), report) == pytest.approx(0.351, abs=1e-3)
    assert us_distance(reading(original, near), original) == pytest.approx(0.817, abs=1e-3)


def test_report_preset_reads_exactly():
    report = preset("report")
    s = report.sensors
    assert (s.sensor_field, s.resource_sensing, s.robot_sensing, s.wall_sensing) == (
        "cone",
        "exact",
        "exact",
        "exact",
    )
    original = preset("original")
    assert (original.sensors.sensor_field, original.sensors.resource_sensing) == ("triangle", "original")


@pytest.mark.parametrize("stale", [False, True])
def test_stale_contacts_see_an_entering_robot_a_step_late(stale):
    """With stale_contacts (the original's JBox2D contacts, found before its physics step moves the bodies)
    a robot that drives into the field is first seen one control step after it got there."""
    sim = preset("report", sensors={"stale_contacts": stale})
    half = sim.sensors.ultrasonic_fov / 2
    # Robot 1 is 2 cm outside the left edge line, 2 m out, and drives square toward the axis.
    outside = math.asin((0.15 + 0.02) / 2.0)
    x, y, _ = ahead(2.0, half + outside)
    batch = scene([[10.0, 10.0, 0.0], [x, y, half - math.pi / 2]], [FAR], sim=sim, morphology=US)
    commands = np.array([[[0.0, 0.0], [1.0, 1.0]]])
    seen = []
    for _ in range(3):
        seen.append(float(batch.observe()[0, 0, 1]) > 0.0)
        batch.act(commands)
        batch.step()
    assert seen == ([False, False, True] if stale else [False, True, True])
