"""Calibration of world=original against the figures of the facts sheet.

The facts sheet's figures are emulations of the original without MASON's shuffled update order, so each
is checked with ``shuffled_order=False``; what the shuffled order (the preset's) changes is shown beside.
"""

import math

import numpy as np
import pytest

from neatm.sim import COLLECTED, KHEPERA, WorldBatch, task_for
from neatm.sim.pickup import BOTTOM, LEFT, TOP, pickups
from neatm.sim.presets import world_config

from ._sim_scenes import FAR, carry, drive, scene, spin_rate, top_speed

FIXED = world_config("original", pickup={"guidance": False}, drive={"shuffled_order": False})
SHUFFLED = world_config("original", pickup={"guidance": False})


@pytest.mark.parametrize(
    "heading, figure",  # facts sheet (a), "Resulting speed": 0.64 west/north/south, 0.26 east, 0.36 at 45
    [(180, 0.64), (90, 0.64), (-90, 0.64), (0, 0.26), (45, 0.36)],
)
def test_top_speed_depends_on_heading(heading, figure):
    assert top_speed(FIXED, math.radians(heading)) == pytest.approx(
        figure, abs=0.01
    )  # measured 0.637/0.256/0.363


def test_shuffled_order_speeds_robots_up():
    # Acting twice before one physics step doubles the force there, and the forward-damping impulse
    # only bites on the speed it finds: on average the robots go faster (measured 0.900 and 0.414).
    west, east = top_speed(SHUFFLED, math.pi), top_speed(SHUFFLED, 0.0)
    assert 0.8 < west < 1.0 and 0.3 < east < 0.5


def test_no_turning_below_a_wheel_difference_of_about_1_47():
    # facts sheet (a), Turning: kinetic ground torque 0.41 N m cancels the wheels' couple below ~1.47,
    # above it the robot spins up to JBox2D's pi/2 per step
    assert [spin_rate(FIXED, d) for d in (0.5, 1.0, 1.4, 1.45)] == [0.0, 0.0, 0.0, 0.0]
    assert 0.3 < spin_rate(FIXED, 1.5) < 1.5  # measured 0.66 rad/s: the threshold is 1.46
    fast = spin_rate(FIXED, 2.0)
    assert 14.0 < fast <= math.pi / 2 * 10  # measured 15.2; cap 15.7
    # shuffled order: a robot acting twice doubles the couple, so it sometimes turns (0.55 rad/s at 1.0)
    assert spin_rate(SHUFFLED, 1.0) > 0.1


@pytest.mark.parametrize(
    "size, n, low, high",
    # facts sheet (a), "Can n robots move a resource": small moves with one at about 0.45 m/s (measured
    # 0.40); medium needs two (measured 0 with one, 0.24 with two); large barely creeps with three,
    # 0 to 0.016 m/s (measured 0.006, 0 with two)
    [(0, 1, 0.3, 0.6), (1, 1, 0.0, 0.01), (1, 2, 0.15, 0.5), (2, 2, 0.0, 0.01), (2, 3, 0.0, 0.03)],
)
def test_robots_needed_to_move_a_resource(size, n, low, high):
    sim = world_config("original", drive={"shuffled_order": False})
    assert low <= carry(sim, size, n) <= high


def test_full_static_friction_would_hold_a_small_resource_against_one_robot():
    # Why static_friction_scale: with pymunk's whole-step static limit (0.6 g = 5.9 N) one robot's 5 N
    # never breaks a small resource loose, which JBox2D's per-iteration test does (facts sheet (a)).
    sim = world_config("original", drive={"shuffled_order": False}, physics={"static_friction_scale": 1.0})
    assert carry(sim, 0, 1) < 0.01


def test_shuffled_order_lets_three_robots_move_a_large_resource():
    # The report's experiment-3 scores suggest large resources did move (facts sheet (a)); with MASON's
    # order three welded robots move one at about 0.13 m/s, two hardly (0.006).
    sim = world_config("original")
    assert carry(sim, 2, 3) > 0.05 and carry(sim, 2, 2) < 0.03


def test_carrier_cannot_turn():
    # facts sheet (b), Steering: welded to a face whose normal points east, the quadrant rule asks for
    # (1, 0) to turn south; |left - right| = 1 < 1.47, so neither robot nor resource turns (and one
    # wheel's 2.5 N, facing east, cannot even slide them)
    sim = world_config("original", drive={"shuffled_order": False})
    batch = scene([[9.5, 12.0, 0.0]], [[10.0, 12.0, 0.0], FAR], sizes=(0, 0), sim=sim)
    batch.attach(0, 0, 0, LEFT, 0)
    heading = batch.robots[0, 0, 2]
    drive(batch, (0.0, 0.0), 50)  # the heuristic overrides the controller
    assert batch.robots[0, 0, 2] == pytest.approx(heading, abs=0.02)
    assert batch.resources[0, 0, 2] == pytest.approx(0.0, abs=0.02)
    assert batch.attached[0, 0] == 0


def test_weld_snaps_the_robot_square_and_the_pair_collides():
    sim = world_config("original")
    batch = scene(
        [[10.1, 12.0 - 0.2 - 0.2, math.radians(60)]], [[10.0, 12.0, 0.3], FAR], sizes=(0, 0), sim=sim
    )
    batch.attach(0, 0, 0, BOTTOM, 0)
    x, y, heading = batch.robots[0, 0, :3]
    assert heading == pytest.approx(0.3 + math.pi / 2)  # facing into the bottom face
    # its front point (r + 1 cm) is on the face's middle
    front = np.array([x, y]) + 0.16 * np.array([math.cos(heading), math.sin(heading)])
    middle = np.array([10.0, 12.0]) + 0.2 * np.array([math.sin(0.3), -math.cos(0.3)])
    np.testing.assert_allclose(front, middle, atol=1e-9)
    assert all(j.collide_bodies for j in batch.worlds[0].joints[(0, 0)])


def field_hits(resource, heading=0.0, in_front=False, skin=0.02, holders=0, sticky=-1, slots=1):
    """What the pickup kernel gives one robot at the origin facing ``heading`` and one small resource."""
    robots = np.array([[[0.0, 0.0, heading]]])
    centers = np.array([[resource]], dtype=float)
    out = np.zeros((1, 1, 3), dtype=np.int64)
    hold, stick = np.array([[holders]]), np.array([[sticky]])
    taken = np.zeros((1, 1, 3), dtype=bool)
    offset = 0.2 if in_front else 0.0
    turns = np.stack([np.cos(robots[..., 2]), np.sin(robots[..., 2])], axis=-1)
    squares = np.stack([np.cos(centers[..., 2]), np.sin(centers[..., 2])], axis=-1)
    pickups(
        robots, centers, turns, squares, np.array([0.2]), np.array([slots]), np.array([[-1]]),
        np.array([[True]]), np.array([True]), hold, stick, taken, 0.15, 0.1, 0.2, offset, skin, math.pi / 4,
        True, 0.375, out,
    )  # fmt: skip
    return int(out[0, 0, 0]), int(out[0, 0, 1])


@pytest.mark.parametrize(
    "face, fires",
    # facts sheet (b), Pickup field: the field is centred on the robot: a face must come within 0.05 +
    # 0.02 m of the centre ahead (9 cm into the body), 0.10 + 0.02 m at the flank (4 cm)
    [(0.15, False), (0.08, False), (0.069, True)],
)
def test_pickup_fires_only_on_penetration_ahead(face, fires):
    assert (field_hits([face + 0.2, 0.0, 0.0])[0] == 0) is fires


@pytest.mark.parametrize("face, fires", [(0.15, False), (0.125, False), (0.115, True)])
def test_pickup_fires_only_on_penetration_at_the_flank(face, fires):
    assert (field_hits([0.0, face + 0.2, 0.0])[0] == 0) is fires


def test_report_field_fires_at_the_rim():
    # the report's field (in front, no skin) sees a resource touching the rim from ahead
    assert field_hits([0.15 + 0.01 + 0.2, 0.0, 0.0], in_front=True, skin=0.0)[0] == 0


def test_cap_and_sticky_side_in_the_kernel():
    touching = [0.0 + 0.06 + 0.2, 0.0, 0.0]  # deep enough to fire
    assert field_hits(touching, holders=1, slots=1)[0] == -1  # at the cap: not even seen
    assert field_hits(touching, holders=1, slots=2, sticky=LEFT)[0] == 0  # its left side: allowed
    assert field_hits(touching, holders=1, slots=2, sticky=TOP)[0] == -1  # another side: refused


def test_pickups_in_an_original_episode_are_rare():
    """Under wandering commands the original's robots pick up far less than the report's (figure in the
    issue note): the field fires only on penetration."""
    counts = {}
    for name in ("original", "report"):
        batch = WorldBatch([KHEPERA] * 2, [5, 6], task_for("exp1"), world_config(name))
        rng = np.random.default_rng(0)
        for k in range(300):
            if k % 20 == 0:
                commands = rng.uniform(-1, 1, (2, 20, 2))
            batch.act(commands)
            batch.step()
        counts[name] = int((batch.attached >= 0).sum() + (batch.status == COLLECTED).sum())
    assert counts["original"] < counts["report"]


def test_box_placement():
    sim, task = world_config("original"), task_for("exp3")
    batches = [WorldBatch([KHEPERA], [s], task, sim) for s in range(3)]
    for batch in batches:
        robots, resources = batch.robots[0, :, :3], batch.resources[0, :, :3]
        assert np.all(robots[:, 1] - 0.15 - 0.015 > 4.0)  # outside the target area's box
        reach = batch.sides / 2 * (np.abs(np.cos(resources[:, 2])) + np.abs(np.sin(resources[:, 2])))
        width = 2 * reach + 0.03
        # the wall quirk: a centre at least one whole box width from every wall
        assert np.all((resources[:, :2] >= width[:, None]) & (resources[:, :2] <= 20 - width[:, None]))


def test_shuffled_order_is_seeded_and_fair():
    sim = world_config("original")
    a, b = (WorldBatch([KHEPERA], [9], task_for("exp2"), sim) for _ in range(2))
    counts = np.zeros(3)
    for _ in range(200):
        for batch in (a, b):
            batch.act(np.full((1, 20, 2), 0.5))
            batch.step()
        counts += np.bincount(a._acts[0], minlength=3)
    np.testing.assert_array_equal(a.robots, b.robots)
    np.testing.assert_allclose(counts / counts.sum(), [0.25, 0.5, 0.25], atol=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("world", ["original", "report"])
def test_full_length_episodes_stay_sound_in_both_worlds(world):
    """Whole 10,000-step exp3 episodes under wandering commands: no failures, nothing leaves the arena,
    no robot faster than its world allows (0.5 m/s kinematic; the force drive's about 1 m/s)."""
    batch = WorldBatch([KHEPERA] * 2, [100, 101], task_for("exp3"), world_config(world))
    rng = np.random.default_rng(0)
    k = 0
    while not batch.done.all():
        if k % 20 == 0:
            commands = rng.uniform(-1, 1, (2, 20, 2))
        batch.act(commands)
        batch.step()
        k += 1
    assert all(r.failure is None for r in batch.results())
    for positions in (batch.robots[..., :2], batch.resources[..., :2]):
        assert np.all((positions > -0.05) & (positions < 20.05))
    assert np.hypot(batch.robots[..., 3], batch.robots[..., 4]).max() <= (0.51 if world == "report" else 1.2)


def test_ground_friction_decision_reads_the_velocity_not_the_force():
    # facts sheet (a): the joint holds its static limits while the body's post-force velocity is below
    # 0.1 m/s and 0.1 rad/s. The force drive once fed this decision the force it applies (mass / 0.1 s
    # times the velocity change) instead of the velocity: a robot then took the static limits while it
    # spun up, and with the shuffled order turned at 9.1 rad/s at a wheel difference of 1.4 (now 2.2;
    # the fixed order's figures are the same either way). The facts sheet gives the rule, not a figure
    # for the shuffled order: the bounds are this emulation's measurement, the fixed order's "no turn
    # below about 1.47" (facts sheet (a), Turning) is test_no_turning_below_a_wheel_difference_of_about_1_47.
    assert 1.0 < spin_rate(SHUFFLED, 1.4) < 4.0
