"""Physics calibration: top speed, turn rate and the 1-2-3 rule of table 2."""

import math

import numpy as np
import pytest

from neatm.sim import SimConfig

from ._sim_scenes import FAR, drive, push, scene

PUSH_ONLY = SimConfig().replace(pickup={"guidance": False})


def test_top_speed():
    batch = scene([[5.0, 10.0, 0.0]], [FAR], sim=PUSH_ONLY)
    drive(batch, (1.0, 1.0), 10)
    x0 = batch.robots[0, 0, 0]
    drive(batch, (1.0, 1.0), 20)
    assert batch.robots[0, 0, 0] - x0 == pytest.approx(1.0, abs=0.01)  # 2 s at 0.5 m/s
    assert np.hypot(*batch.robots[0, 0, 3:5]) == pytest.approx(0.5, abs=0.005)
    assert batch.robots[0, 0, 1] == pytest.approx(10.0, abs=1e-3)  # straight


def test_half_speed_is_proportional():
    batch = scene([[5.0, 10.0, math.pi / 2]], [FAR], sim=PUSH_ONLY)
    drive(batch, (0.5, 0.5), 30)
    assert batch.robots[0, 0, 4] == pytest.approx(0.25, abs=0.005)


@pytest.mark.parametrize("wheels, rate", [((-1.0, 1.0), 5.0), ((1.0, -1.0), -5.0), ((0.0, 1.0), 2.5)])
def test_turn_rate(wheels, rate):
    batch = scene([[5.0, 10.0, 0.0]], [FAR], sim=PUSH_ONLY)
    drive(batch, wheels, 10)
    assert batch.robots[0, 0, 5] == pytest.approx(rate, abs=0.02)  # left turns are positive


def test_arc_follows_differential_drive():
    """With one wheel stopped the robot circles the stopped wheel: radius half the axle."""
    batch = scene([[5.0, 10.0, 0.0]], [FAR], sim=PUSH_ONLY)
    start = batch.robots[0, 0, :2].copy()
    drive(batch, (0.0, 1.0), 13)  # 1.3 s at 2.5 rad/s: about half a turn
    heading = batch.robots[0, 0, 2]
    centre = start + [0.0, 0.1]  # the left wheel
    assert np.hypot(*(batch.robots[0, 0, :2] - centre)) == pytest.approx(0.1, abs=0.01)
    assert heading == pytest.approx(2.5 * 1.3 - 0.08, abs=0.1)  # minus the spin-up


CASES = [(size, n, line) for size in range(3) for n in range(1, 5) for line in (False, True)]


@pytest.mark.parametrize("size, n, line", CASES)
def test_one_two_three_rule(size, n, line):
    moved = push(PUSH_ONLY, size, n, line) * 3  # metres in 3 s (30 control steps)
    if n >= size + 1:
        assert moved > 0.3, f"{n} robots should move a size-{size} resource"
    else:
        assert moved < 0.02, f"{n} robots should not move a size-{size} resource"


@pytest.mark.parametrize("size, n, line", CASES)
def test_rule_holds_with_15_degree_heading_error(size, n, line):
    moved = push(PUSH_ONLY, size, n, line, error=math.radians(15)) * 3  # metres in 3 s
    if n >= size + 1:
        assert moved > 0.3
    else:
        assert moved < 0.02
