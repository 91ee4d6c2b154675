"""world=original's ultrasonic readings of the walls against the running original's (issue 19).

The original's figures are data (neatm/sim/data/original_ultrasonic.json, measured by
benchmarks/original/harness/UltrasonicWalls.java, its command stored in the file): a robot carrying the
Khepera's three ultrasonic sensors near each wall with its heading on an axis or within 1e-3 rad of one
("along": a field runs along the wall), and random poses ("control"). sim.sensors.jbox2d_rotation does
the original's wall arithmetic in float32 through JBox2D's sine table, so every reading must equal the
original's rounded to float32 (the observation's type), exactly.
"""

from __future__ import annotations

import json
from functools import cache

import numpy as np
import pytest

from neatm.sim.calibration import ORIGINAL_DATA, original_ultrasonic, ultrasonic_wall_readings
from neatm.sim.presets import world_config
from neatm.sim.sensors import jbox2d_sincos, lut_rot

OFF = {"sensors": {"jbox2d_rotation": False}}


@cache
def _readings(name: str, world: str = "original", jbox2d: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(neatm's, the original's rounded to float32) readings of one case set, float64 (N, 3)."""
    rows = np.array(original_ultrasonic()[name])
    sim = world_config(world, sensors={"jbox2d_rotation": jbox2d})
    mine = ultrasonic_wall_readings(sim, rows[:, :3]).astype(np.float64)
    return mine, rows[:, 3:].astype(np.float32).astype(np.float64)


def test_the_stored_cases_are_the_harness_s():
    data = original_ultrasonic()
    assert "UltrasonicWalls" in data["command"]
    assert len(data["along"]) == 1872 and len(data["control"]) == 128
    along = np.array(data["along"])
    # every axis with offsets up to +-1e-3 rad, on both sides of zero
    off = (along[:, 2] + np.pi) % (np.pi / 2)
    off = np.minimum(off, np.pi / 2 - off)
    assert off.max() < 1.1e-3 and (along[:, 2] < 0).any()


@pytest.mark.parametrize("name", ["along", "control"])
def test_world_original_reads_the_walls_as_the_original_float32_exactly(name):
    mine, theirs = _readings(name)
    assert np.count_nonzero(mine != theirs) == 0, np.argwhere(mine != theirs)[:10]


def test_without_the_switch_fields_along_walls_read_differently():
    # float64 rotations cannot follow the table: 3578 of the 5616 readings differ, 1565 by more than 1e-4
    # (the measured "before"); a heading within 5.5e-5 rad of an axis is on it for the original
    mine, theirs = _readings("along", jbox2d=False)
    assert np.count_nonzero(np.abs(mine - theirs) > 1e-4) > 1000


def test_the_control_set_hardly_changes_with_the_switch():
    # away from parallel the float32 sums move a reading by at most a few 1e-3 (13 of 384 by more than 1e-4)
    on, _ = _readings("control")
    off, _ = _readings("control", jbox2d=False)
    assert np.abs(on - off).max() < 1e-2
    assert np.count_nonzero(np.abs(on - off) > 1e-4) <= 20


def test_the_switch_does_nothing_without_the_original_wall_rule():
    # world=report reads walls exactly (float64): jbox2d_rotation on or off, the same readings
    on, _ = _readings("along", "report", True)
    off, _ = _readings("along", "report", False)
    assert np.array_equal(on, off)
    assert not world_config("report").sensors.jbox2d_rotation
    assert not world_config("neatm").sensors.jbox2d_rotation
    assert world_config("original").sensors.jbox2d_rotation


def test_the_kernels_lookup_is_the_fork_s_table():
    data = json.loads(ORIGINAL_DATA.with_name("original_lut.json").read_text())
    for angle, _, _, c, s in data["rows"]:
        assert lut_rot(np.float32(angle)) == (np.float32(c), np.float32(s))
    angles = np.random.default_rng(0).uniform(-20.0, 20.0, 2000).astype(np.float32)
    cos, sin = jbox2d_sincos(angles)
    for a, c, s in zip(angles, cos, sin, strict=True):
        assert lut_rot(a) == (c, s)
