"""Calibration of world=report: table 2's one/two/three rule as a matrix, the cap and the sticky side."""

import math

import pytest

from neatm.sim import COLLECTED
from neatm.sim.presets import world_config

from ._sim_scenes import FAR, drive, push, scene

NORTH = math.pi / 2
PUSH_ONLY = world_config("report", pickup={"guidance": False})


@pytest.mark.parametrize("line", [False, True])
@pytest.mark.parametrize("size", [0, 1, 2])
def test_table_2_rule_holds_sharply(size, line):
    """Table 2: n robots move a resource of size k exactly when n >= k + 1 (measured: 1.2-1.5 m in 3 s
    when enough, 3-4 mm when one short)."""
    moved = [push(PUSH_ONLY, size, n, line) * 3 for n in (1, 2, 3)]  # metres in 3 s
    for n, distance in zip((1, 2, 3), moved, strict=True):
        if n >= size + 1:
            assert distance > 1.0, (n, moved)
        else:
            assert distance < 0.01, (n, moved)


def facing(x, y, heading):
    """A robot whose front touches a point: its centre 0.17 m behind it."""
    return [x - 0.17 * math.cos(heading), y - 0.17 * math.sin(heading), heading]


def test_cap_one_robot_per_small_resource():
    side = 0.4
    robots = [facing(9.9, 12.0 - side / 2, NORTH), facing(10.1, 12.0 - side / 2, NORTH)]
    batch = scene([*robots], [[10.0, 12.0, 0.0], FAR], sizes=(0, 0), sim=world_config("report"))
    drive(batch, (0.0, 0.0), 2)
    assert sorted(batch.attached[0].tolist()) == [-1, 0] and batch.holders[0, 0] == 1


def test_sticky_side_and_cap_of_a_medium_resource():
    h = 0.3
    robots = [
        facing(9.85, 12.0 - h, NORTH),  # bottom side: first, fixes the sticky side
        facing(10.0 - h, 12.0, 0.0),  # left side: refused
        facing(10.15, 12.0 - h, NORTH),  # bottom side: the second slot
    ]
    batch = scene(robots, [[10.0, 12.0, 0.0], FAR], sizes=(1, 0), sim=world_config("report"))
    drive(batch, (0.0, 0.0), 2)
    assert batch.attached[0].tolist() == [0, -1, 0]
    assert batch.holders[0, 0] == 2 and batch.sticky[0, 0] >= 0


def test_cap_refuses_a_third_robot_on_a_medium_resource():
    h = 0.3
    robots = [facing(x, 12.0 - h, NORTH) for x in (9.8, 10.0, 10.2)]
    robots[1][1] -= 0.4  # behind the others at first
    batch = scene(robots, [[10.0, 12.0, 0.0], FAR], sizes=(1, 0), sim=world_config("report"))
    drive(batch, (0.0, 0.0), 2)
    assert batch.holders[0, 0] == 2 and batch.attached[0, 1] == -1


def test_guided_team_collects_a_medium_resource():
    h = 0.3
    robots = [facing(9.85, 7.0 - h, NORTH), facing(10.15, 7.0 - h, NORTH)]
    batch = scene(robots, [[10.0, 7.0, 0.0], FAR], sizes=(1, 0), sim=world_config("report"))
    for _ in range(600):
        drive(batch, (0.0, 0.0), 1)
        if batch.status[0, 0] == COLLECTED:
            break
    assert batch.results()[0].collected_by == (2,)
    assert batch.holders[0, 0] == 0 and batch.sticky[0, 0] == -1  # released and reset
