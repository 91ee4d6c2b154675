"""Calibration of world=original against the running original and the facts sheet.

The running original's figures (MASON's shuffled order and a fixed one) are data measured by its own
harness (neatm/sim/data/original_calibration.json, benchmarks/original): each calibration figure is
checked against them. The facts sheet's emulated drive figures have no shuffled order, so those are
checked with ``drive={"shuffled_order": False}``.
"""

import json
import math

import numpy as np
import pytest

from neatm.sim import COLLECTED, KHEPERA, WorldBatch, task_for
from neatm.sim.calibration import (
    ORIGINAL_DATA,
    behaviour_records,
    carrier_delivery,
    matches,
    measure_original,
    original_behaviours,
    original_data,
    original_figures,
    original_row,
    pickup_probe,
    replay_order,
    wall_squaring,
)
from neatm.sim.pickup import BOTTOM, LEFT, TOP, PickupArrays, PickupSettings, pickups
from neatm.sim.presets import world_config
from neatm.sim.sensors import jbox2d_sincos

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


#: Figures world=original does not reach (measured by ``python -m neatm.sim.calibration``; the issue-19
#: report says why): strict, so that reaching one fails here until it is moved out of this set.
MISSES = {
    # one robot on a medium box: the original's weld pose starts static (fixed order: 0) and its static
    # friction holds part of the shuffled runs; pymunk's Coulomb limit (static_friction_scale 1/3) lets
    # go sooner and the bounce then carries it at the large boxes' pace: 0.254 vs 0.172
    "medium, 1 joined robot(s), at weld pose, steps 0-30 (m/s)",
    # elastic pushing of a box that pymunk's static limit holds longer: 0.203 vs 0.305, 0.422 vs 0.504,
    # 0.020 vs 0.062
    "medium, 1 robot(s) pushing, pickup off (m/s)",
    "medium, 3 robot(s) pushing, pickup off (m/s)",
    "large, 1 robot(s) pushing, pickup off (m/s)",
    # robots pushing with the pickup on: world=original binds about twice as many (0.6 / 0.9 / 1.1 of 2 / 2
    # / 3 pushing small / medium / medium, against 0.2 / 0.4 / 0.5)
    "small, 2 robot(s) pushing, pickup on: robots bound after 30 steps",
    "medium, 2 robot(s) pushing, pickup on: robots bound after 30 steps",
    "medium, 3 robot(s) pushing, pickup on: robots bound after 30 steps",
    "large, 3 robot(s) pushing, pickup on: robots bound after 30 steps",  # 1.8 against 1.4
    "carrier facing east, resource displacement over 100 steps (m)",  # 0.94 vs 1.47 m
}


@pytest.mark.parametrize(
    "label, unit",
    [
        pytest.param(label, unit, marks=[pytest.mark.xfail(strict=True)] if label in MISSES else [])
        for label, unit, _ in original_figures()
    ],  # fmt: skip
)
def test_figure_against_the_running_original(label, unit):
    """Each calibration figure of world=original (shuffled, neatm seeds 0-9) within 15 % or the unit's
    tolerance of the running original's shuffled mean (neatm/sim/data/original_calibration.json)."""
    mine = float(np.mean(measure_original(label)))
    theirs = original_row(label)["shuffled"]["mean"]
    assert matches(unit, mine, theirs), f"world=original {mine:.3f}, the original {theirs:.3f}"


@pytest.mark.parametrize(
    "label", [label for label, _, _ in original_figures() if label.startswith(("top speed", "turn rate"))]
)
def test_fixed_order_drive_figures_match_the_original(label):
    # The fixed order's drive figures matched the original to three digits before issue 19; the weld
    # and friction changes must leave them so (top speeds within 0.01 m/s, turning within 0.2 rad/s).
    mine = measure_original(label, world_config("original", drive={"shuffled_order": False}), 1)[0]
    theirs = original_row(label)["fixed"]
    assert mine == pytest.approx(theirs, abs=0.01 if label.startswith("top") else 0.2)


def test_weld_bounce_is_what_carries_a_large_resource():
    # Measured in the original (benchmarks/original/harness/WeldTrace.java): a welded carrier leaves each
    # step separating from its face (0.55 m/s on a large box) and the forward-damping impulse then reads
    # it moving backwards. Without weld_bounce pymunk's pair moves together, its momentum is damped away
    # and two robots barely move a large box (0.008 m/s against the original's 0.216).
    label = "large, 2 joined robot(s), at weld pose, steps 0-30 (m/s)"
    assert np.mean(measure_original(label, world_config("original", pickup={"weld_bounce": False}), 5)) < 0.03
    assert np.mean(measure_original(label, world_config("original"), 5)) > 0.15


def test_weld_bounce_leaves_pushing_alone():
    # weld_bounce only changes what a welded robot's drive reads: unwelded pushers are bit for bit the same
    label = "large, 2 robot(s) pushing, pickup off (m/s)"
    off = world_config("original", pickup={"weld_bounce": False})
    assert measure_original(label, off, 3) == measure_original(label, world_config("original"), 3)


def test_full_static_friction_would_hold_a_small_resource_against_one_robot():
    # Why static_friction_scale: with pymunk's whole-step static limit (0.6 g = 5.9 N) one robot's 5 N
    # never breaks a small resource loose, which JBox2D's per-iteration test does (facts sheet (a)).
    sim = world_config("original", drive={"shuffled_order": False}, physics={"static_friction_scale": 1.0})
    assert carry(sim, 0, 1) < 0.01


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
    settings = PickupSettings(
        depth=0.1, width=0.2, offset=offset, skin=skin, alignment=math.pi / 4, use_sticky=True, reach=0.375
    )
    arrays = PickupArrays(
        robots, centers, turns, squares, np.array([0.2]), np.array([slots]), np.array([[-1]]),
        np.array([[True]]), np.array([True]), hold, stick, taken, out,
    )  # fmt: skip
    pickups(settings, arrays)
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


def _behaviour(kind, name):
    theirs = original_behaviours()[kind][name]
    return theirs, behaviour_records(kind, name, seeds=len(theirs))


@pytest.mark.parametrize(
    "facing",
    # the original's east / west carriers drift off the quadrant rule's (1, 0) / (0, -1) line and deliver
    # (10 of 10, median step 391 / 397); world=original's hold their heading into the east wall: 0 of 10
    [
        "north",
        *(pytest.param(f, marks=pytest.mark.xfail(strict=True)) for f in ("east", "west", "east-wall")),
    ],
)
def test_carriers_deliver_as_the_original_does(facing):
    theirs, mine = _behaviour("carrier", facing)
    delivered = [[r["delivered_at"] for r in rs if r["delivered_at"] > 0] for rs in (theirs, mine)]
    assert len(delivered[1]) == len(delivered[0])
    assert np.median(delivered[1]) == pytest.approx(np.median(delivered[0]), rel=0.15)


@pytest.mark.xfail(
    strict=True
)  # the original squares up (0.000 rad, 0.07 m); world=original 0.192 rad, 6.3 m
def test_walls_square_the_robot_as_in_the_original():
    theirs, mine = _behaviour("wall", "-")
    for key, tolerance in (("off_square", 0.05), ("moved", 0.3)):
        assert np.mean([r[key] for r in mine]) == pytest.approx(
            np.mean([r[key] for r in theirs]), abs=tolerance
        )


@pytest.mark.parametrize(
    # three on a large box: 2.2 bound against 1.7
    "name",
    ["medium 2", "medium 3", "large 2", pytest.param("large 3", marks=pytest.mark.xfail(strict=True))],
)
def test_robots_approaching_a_box_bind_as_in_the_original(name):
    theirs, mine = _behaviour("approach", name)
    assert matches("robots", np.mean([r["bound"] for r in mine]), np.mean([r["bound"] for r in theirs]))


@pytest.mark.slow
@pytest.mark.parametrize("experiment", ["exp2", "exp3"])
def test_wandering_episodes_pick_up_as_often_as_the_original(experiment):
    # 10 episodes of 10,000 steps each: pickups 7.5 / 7.6 per episode against the original's 7.2 / 8.7
    theirs, mine = _behaviour("episode", experiment)
    assert matches("robots", np.mean([r["pickups"] for r in mine]), np.mean([r["pickups"] for r in theirs]))


@pytest.mark.parametrize(
    "heading",
    # east: world=original binds sooner (median step 53 against 89.5)
    ["west", "south", "north", pytest.param("east", marks=pytest.mark.xfail(strict=True))],
)
def test_pickup_binds_as_late_as_in_the_original(heading):
    # Measured in the original (Calib's probe): a robot driving into a box face bounces off it for up to
    # 200 steps before the pickup (its field inside the body) binds it; world=original binds as late,
    # within 15 % or 20 steps of the original's median step, with 5 mm of skin, not 2 cm (pickup_skin)
    (probe,) = [p for p in original_data()["probes"] if p["heading"] == heading and p["order"] == "shuffled"]
    angle = {"west": math.pi, "east": 0.0, "south": -math.pi / 2, "north": math.pi / 2}[heading]
    sim = world_config("original")
    steps = [t for t in (pickup_probe(sim, angle, seed=k) for k in range(probe["runs"])) if t > 0]
    assert abs(np.median(steps) - np.median(probe["steps"])) <= max(20, 0.15 * np.median(probe["steps"]))


def test_the_skin_made_pickups_too_eager():
    # With the facts sheet's 2 cm of JBox2D polygon skin the field fires at the first impacts: a robot
    # driving north into a box face is bound by step 114 in every run, the original's median is 162
    sim = world_config("original", pickup={"pickup_skin": 0.02})
    steps = [pickup_probe(sim, math.pi / 2, seed=k) for k in range(10)]
    assert max(steps) < 120


#: The solver-order switches (off in world=original; measured trade-offs in docs/worlds.md).
BEFORE = {"physics": {"friction_before_solve": True}}
KICK = {
    "physics": {"friction_before_solve": True, "kick_before_solve": True},
    "pickup": {"weld_bounce": False},
}
#: JBox2D's order as far as pymunk follows it: the kick seen by restitution, bodies moved with the
#: solved velocity, the friction not seen by restitution and run as the joint's own passes.
JBOX2D = {"physics": {
    "friction_before_solve": True, "kick_before_solve": True, "kick_keeps_positions": True,
    "bounce_before_friction": True, "friction_per_iteration": True,
}}  # fmt: skip
ORDERS = [BEFORE, KICK, JBOX2D]
ORDER_IDS = ["friction_before_solve", "kick_before_solve", "jbox2d_order"]


@pytest.mark.parametrize("switches", ORDERS, ids=ORDER_IDS)
def test_solver_order_switches_keep_the_fixed_drive_figures(switches):
    fixed = world_config("original", drive={"shuffled_order": False}, **switches)
    for heading, figure in ((math.pi, 0.637), (0.0, 0.256), (math.pi / 4, 0.363)):
        assert top_speed(fixed, heading) == pytest.approx(figure, abs=0.002)
    assert [spin_rate(fixed, d) for d in (0.5, 1.0, 1.4)] == [0.0, 0.0, 0.0]


def test_kick_before_solve_turns_exactly_as_the_original_in_fixed_order():
    # the original's fixed order: 0.672 / 3.965 / 15.396 rad/s at wheel differences 1.5 / 1.6 / 2.0
    # (pymunk's force path: 0.658 / 3.886 / 15.237): Box2D moves a body after its solve, with the
    # velocity the drive and friction leave it
    fixed = world_config("original", drive={"shuffled_order": False}, **KICK)
    got = [spin_rate(fixed, d) for d in (1.5, 1.6, 2.0)]
    assert got == pytest.approx([0.672, 3.965, 15.396], abs=0.002)


@pytest.mark.parametrize("switches", [BEFORE, JBOX2D], ids=["friction_before_solve", "jbox2d_order"])
def test_friction_before_solve_squares_a_robot_at_a_wall(switches):
    # the impact's contact friction spins the robot and, with the ground friction before the solve,
    # the spin survives the step as in JBox2D (the original: 0.000 rad off square, 0.07 m moved; the
    # kick alone, written as the velocity the body then moves with, loses it: 0.192 rad, 7.3 m)
    sim = world_config("original", **switches)
    off, moved = zip(*(wall_squaring(sim, seed=k) for k in range(5)), strict=True)
    assert max(off) < 0.01 and np.mean(moved) < 0.3


@pytest.mark.parametrize("switches", ORDERS, ids=ORDER_IDS)
def test_solver_order_switches_let_an_east_facing_carrier_deliver(switches):
    # world=original's carrier facing east never delivers; with each switch it does, slower than the
    # original's (median step 1177 / 670 / 1246 against 391)
    sim = world_config("original", **switches)
    assert all(carrier_delivery(sim, "east", seed=k) > 0 for k in range(3))


def test_jbox2d_order_delivers_west_and_at_the_wall_as_often_as_the_original():
    # the original: 10 of 10 facing west (median step 397) and facing east at the east wall (431);
    # JBOX2D 10 of 10 each (median 796 / 1370), world=original 0 of 10
    sim = world_config("original", **JBOX2D)
    for facing in ("west", "east-wall"):
        assert all(carrier_delivery(sim, facing, seed=k) > 0 for k in range(3)), facing


#: benchmarks/original/harness/PushTrace.java's traces (the command is stored with them).
ORIGINAL_PUSHTRACE = json.loads(ORIGINAL_DATA.with_name("original_pushtrace.json").read_text())


def _push_trace(sim, steps=30):
    side = sim.arena.resource_sides()[1]
    batch = scene([[10.0, 12.0 - side / 2 - 0.152, math.pi / 2]], [[10.0, 12.0, 0.0]], sizes=(1,), sim=sim)
    out = []
    for _ in range(steps):
        drive(batch, (1.0, 1.0), 1)
        out.append((float(batch.resources[0, 0, 4]), float(batch.robots[0, 0, 4])))
    return out


def test_jbox2d_order_pushes_a_medium_box_step_by_step_as_the_original_in_fixed_order():
    # PushTrace (fixed order): each impact leaves box and robot separating at exactly the robot's
    # kicked approach (0.270 and -0.554 m/s), kinetic friction slows the box by 0.1 m/s a step and
    # the friction joint's passes stop it once it falls below 0.1 m/s: a 3-step cycle. JBox2D's 1 cm
    # polygon skin makes the first contact one step before pymunk's, so the cycles are compared a step
    # apart. world=original (robot -0.38 m/s after an impact, the box never stopped) misses by 0.1.
    theirs = [(r["box_vy"], r["robot_vy"]) for r in ORIGINAL_PUSHTRACE["fixed"]]
    sim = world_config("original", drive={"shuffled_order": False}, pickup={"guidance": False}, **JBOX2D)
    mine = _push_trace(sim)
    assert np.allclose(mine[4:30], theirs[3:29], atol=0.01)


@pytest.mark.xfail(strict=True, reason="shuffled pushes stay 25-35 % slow with the JBox2D order: 0.208 vs "
                   "0.305 m/s for one robot and a medium box (the fixed order's cycle matches)")
def test_jbox2d_order_pushes_a_medium_box_as_fast_as_the_original_in_shuffled_order():
    label = "medium, 1 robot(s) pushing, pickup off (m/s)"
    mine = float(np.mean(measure_original(label, world_config("original", **JBOX2D))))
    assert matches("m/s", mine, original_row(label)["shuffled"]["mean"])


def test_kick_before_solve_carries_as_the_original_without_weld_bounce():
    # the contact's bounce sees the kick, so the welded pair's separation comes from pymunk's own contact
    sim = world_config("original", **KICK)
    for size, n in ((0, 1), (1, 1), (1, 2), (2, 1), (2, 2), (2, 3)):
        label = f"{('small', 'medium', 'large')[size]}, {n} joined robot(s), at weld pose, steps 0-30 (m/s)"
        mine = float(np.mean(measure_original(label, sim)))
        assert matches("m/s", mine, original_row(label)["shuffled"]["mean"]), (label, mine)


def test_jbox2d_sincos_is_the_original_fork_s_lookup_table():
    # LutProbe.java: MathUtils.cos / sin and Rot.set's c / s for 100 angles (36 within 1e-3 rad of the
    # axes), all float32-exact; float64 cos / sin differ from them by up to 5.3e-5
    data = json.loads(ORIGINAL_DATA.with_name("original_lut.json").read_text())
    assert data["settings"].startswith("settings lut true lerp false")
    rows = np.array(data["rows"], dtype=np.float32)
    c, s = jbox2d_sincos(rows[:, 0])
    assert np.array_equal(c, rows[:, 1]) and np.array_equal(s, rows[:, 2])
    assert np.array_equal(rows[:, 1], rows[:, 3]) and np.array_equal(rows[:, 2], rows[:, 4])


#: JBox2D's order with its polygon skin, its position correction and its friction between the contacts.
CONTACTS = {"physics": {
    **JBOX2D["physics"], "polygon_skin": 0.01, "collision_bias": 0.107, "friction_between_contacts": True,
}}  # fmt: skip


def _replayed_push(sim, trace):
    """One robot pushing a medium box (PushTrace's scene) with the original's update order of ``trace``;
    the velocities as PushTrace prints them (after the whole MASON step: a robot that acted after the
    physics has its damping impulse already, 80 % of its forward momentum, capped at 1 N s)."""
    side = sim.arena.resource_sides()[1]
    batch = scene([[10.0, 12.0 - side / 2 - 0.152, math.pi / 2]], [[10.0, 12.0, 0.0]], sizes=(1,), sim=sim)
    replay_order(batch, [r["robot_before_physics"] for r in trace])
    out = []
    for row in trace:
        drive(batch, (1.0, 1.0), 1)
        robot = float(batch.robots[0, 0, 4])
        if not row["robot_before_physics"]:
            robot -= 0.8 * min(max(sim.arena.robot_mass * robot, -1.0), 1.0) / sim.arena.robot_mass
        out.append((float(batch.resources[0, 0, 4]), robot))
    return out


def test_polygon_skin_makes_the_first_contact_when_the_original_does():
    # JBox2D's 1 cm polygon skin: the robot, 2 mm from the face, meets the box in the first step, so the
    # fixed-order push repeats PushTrace's velocities step for step with no step's lag (without the skin,
    # a step later: the test above)
    theirs = [(r["box_vy"], r["robot_vy"]) for r in ORIGINAL_PUSHTRACE["fixed"]]
    sim = world_config("original", drive={"shuffled_order": False}, pickup={"guidance": False}, **CONTACTS)
    assert np.allclose(_push_trace(sim), theirs, atol=0.006)


def test_contact_switches_replay_the_original_s_shuffled_push_step_by_step():
    # PushTrace with MASON seed 1, neatm driven by the same update order: with the skin, Box2D-like
    # position correction and the friction between the contacts, every impact of the first 15 steps
    # agrees to 1e-4 m/s (the JBox2D order alone: the box 0.045 m/s slower after step 16's impact, the
    # robot having met its friction's passes before the contact, not after it); step 15 differs as
    # neatm's gap ends 0.7 mm inside the skin's edge where the original's ends 0.2 mm outside it
    trace = ORIGINAL_PUSHTRACE["shuffled_seed_1"]
    sim = world_config("original", pickup={"guidance": False}, **CONTACTS)
    mine = _replayed_push(sim, trace)
    theirs = [(r["box_vy"], r["robot_vy"]) for r in trace]
    assert np.allclose(mine[:15], theirs[:15], atol=0.002)
    jbox2d = _replayed_push(world_config("original", pickup={"guidance": False}, **JBOX2D), trace)
    assert not np.allclose(jbox2d[:15], theirs[:15], atol=0.002)


@pytest.mark.xfail(strict=True, reason="with the contact switches shuffled pushes are 15-25 % slow: 0.255 vs "
                   "0.305 m/s for one robot and a medium box (the JBox2D order alone: 0.208)")
def test_contact_switches_push_a_medium_box_as_fast_as_the_original_in_shuffled_order():
    label = "medium, 1 robot(s) pushing, pickup off (m/s)"
    mine = float(np.mean(measure_original(label, world_config("original", **CONTACTS))))
    assert matches("m/s", mine, original_row(label)["shuffled"]["mean"])


def test_contact_switches_keep_carriers_and_walls_as_the_original():
    # the skin, the position correction and the friction between the contacts leave what the JBox2D
    # order fixed: walls square the robot (0.000 rad, 0.09 m against 0.000, 0.07) and carriers facing
    # east deliver (10 of 10, median step 1500 against 391)
    sim = world_config("original", **CONTACTS)
    off, moved = zip(*(wall_squaring(sim, seed=k) for k in range(3)), strict=True)
    assert max(off) < 0.01 and np.mean(moved) < 0.3
    assert all(carrier_delivery(sim, "east", seed=k) > 0 for k in range(2))


# sim.physics.box2d_positions: Box2D's position solver after each pymunk step, with Chipmunk's own
# correction off (collision_bias 1.0) on top of the contact switches
POSITIONS = {"physics": {**CONTACTS["physics"], "collision_bias": 1.0, "box2d_positions": True}}


def test_box2d_positions_correct_as_box2d_s_position_solver():
    from neatm.sim.positions import correct, work_arrays

    # a robot (circle r 0.15) 3 cm into a wall's 1 cm skin, at rest: three passes of 20 % of the overlap
    # beyond the 5 mm slop, 5.0 + 4.0 + 3.2 mm, all to the robot (the wall is static, the point its centre)
    pose, still = np.array([[0.15 + 0.01 - 0.03, 10.0, 0.3]]), np.zeros((1, 3))
    ci, cf = work_arrays(1)
    out = np.zeros((1, 3))
    none = np.zeros(0)
    assert correct(pose, still, 0.1, np.ones(1), np.ones(1), 1, 0.15, none, 0.01, 20.0, ci, cf, out) == 1
    assert out[0] == pytest.approx([0.005 + 0.004 + 0.0032, 0.0, 0.0], abs=1e-12)
    # within the slop nothing moves; moving out of the wall by the step's velocity, nothing either
    pose[0, 0] = 0.15 + 0.01 - 0.004
    correct(pose, still, 0.1, np.ones(1), np.ones(1), 1, 0.15, np.zeros(0), 0.01, 20.0, ci, cf, out)
    assert not out.any()
    pose[0, 0] = 0.15 + 0.01 - 0.03
    correct(pose, np.array([[0.5, 0.0, 0.0]]), 0.1, np.ones(1), np.ones(1), 1, 0.15, np.zeros(0), 0.01, 20.0,
            ci, cf, out)  # fmt: skip
    assert not out.any()
    # two robots 2 cm into each other, masses 1 and 3: split by inverse mass, along the line of centres
    pose = np.array([[10.0, 10.0, 0.0], [10.28, 10.0, 0.0]])
    ci, cf = work_arrays(2)
    out = np.zeros((2, 3))
    correct(pose, np.zeros((2, 3)), 0.1, np.array([1.0, 1 / 3]), np.ones(2), 2, 0.15, np.zeros(0), 0.01, 20.0,
            ci, cf, out)  # fmt: skip
    assert out[0, 0] < 0 < out[1, 0] and out[0, 0] == pytest.approx(-3 * out[1, 0]) and not out[:, 1:].any()
    # two boxes face to face, 3 cm into each other's skins: a two-point contact, pushed apart evenly (Box2D
    # solves the points one after the other, so each box turns a little: 2.3e-4 rad)
    pose = np.array([[10.0, 10.0, 0.0], [10.59, 10.0, 0.0]])
    out = np.zeros((2, 3))
    assert correct(pose, np.zeros((2, 3)), 0.1, np.ones(2), np.ones(2), 0, 0.15, np.array([0.3, 0.3]), 0.01,
                   20.0, ci, cf, out) == 1  # fmt: skip
    assert ci[0, 3] == 2 and out[0, 0] == pytest.approx(-out[1, 0]) and out[1, 0] > 0.002
    assert abs(out[:, 2]).max() < 1e-3


def test_box2d_positions_need_the_positions_that_move_with_the_last_solve():
    with pytest.raises(ValueError, match="box2d_positions needs physics.kick_keeps_positions"):
        world_config("original", physics={"box2d_positions": True})
    with pytest.raises(ValueError, match="rest_only_untouched needs physics.box2d_positions"):
        world_config("original", physics={**CONTACTS["physics"], "rest_only_untouched": True})


def test_box2d_positions_replay_the_original_s_push_gaps():
    # PushTrace, MASON seed 1, replayed with its update order: where the robot is against the box (the
    # centres' distance) after each step agrees with the original's to 0.1 mm over 29 steps (measured
    # 0.05 mm; the records after step k + 1 hold where Box2D's step k ended). Without the pass (collision
    # bias 1.0: no correction) resting overlaps are never pushed out, 0.7 mm off by step 14 and 21 cm by
    # step 28; Chipmunk's own correction (the contact switches' 0.107) is 3.6 cm off by step 14
    trace = ORIGINAL_PUSHTRACE["shuffled_seed_1"]
    theirs = np.array([r["gap"] for r in trace])[:-1]

    def gaps(physics):
        sim = world_config("original", pickup={"guidance": False}, **physics)
        side = sim.arena.resource_sides()[1]
        robot = [10.0, 12.0 - side / 2 - 0.152, math.pi / 2]
        batch = scene([robot], [[10.0, 12.0, 0.0]], sizes=(1,), sim=sim)
        replay_order(batch, [r["robot_before_physics"] for r in trace])
        out = []
        for _ in trace:
            drive(batch, (1.0, 1.0), 1)
            out.append(batch.resources[0, 0, 1] - batch.robots[0, 0, 1])
        return np.array(out[1:])

    assert np.abs(gaps(POSITIONS) - theirs).max() < 1e-4
    assert np.abs(gaps(CONTACTS) - theirs)[:15].max() > 0.02
    unbiased = {"physics": {**CONTACTS["physics"], "collision_bias": 1.0}}
    assert np.abs(gaps(unbiased) - theirs).max() > 0.1


def test_box2d_positions_keep_resting_contacts_sound():
    # three robots nose to tail driving north into the wall for 20 s: with no correction (bias 1.0) they
    # sink into one another (measured: 33 cm on average over the last 10 s); Box2D's pass keeps them within
    # a few centimetres (measured 2.3 cm on average, 4.9 at worst; Chipmunk's 0.107 bias: 6.1, 7.3)
    def mean_gap(physics):
        sim = world_config("original", pickup={"guidance": False}, drive={"shuffled_order": False}, **physics)
        batch = scene([[10.0, 19.0 - 0.4 * i, math.pi / 2] for i in range(3)], [FAR], sim=sim)
        out = []
        for step in range(200):
            drive(batch, (1.0, 1.0), 1)
            y = batch.robots[0, :, 1]
            if step >= 100:
                out.append(min(20.0 - y[0] - 0.15, y[0] - y[1] - 0.3, y[1] - y[2] - 0.3))
        return float(np.mean(out))

    assert mean_gap(POSITIONS) > -0.04
    assert mean_gap({"physics": {**CONTACTS["physics"], "collision_bias": 1.0}}) < -0.2


def test_rest_only_untouched_keeps_a_pushed_box_kinetic_as_jbox2d_s_passes_do():
    # MASON seed 3 of benchmarks/original/pushmason.txt (origharness.PushMason 1 100): the pusher's update
    # order and the box's velocity after steps 0-6. In step 6 the robot, kicked into the moving box, leaves
    # it at 0.4051 m/s (a 1-D replay of JBox2D's iterations: the same); the ground pivot that stops a body
    # whose passes alone would bring it to rest left it at 0.3507 (0.2 N s of friction too much)
    order, theirs = "1100011", [0.2261, 0.1257, 0.0, 0.0, 0.2675, 0.1668, 0.4051]

    def box(physics):
        sim = world_config("original", pickup={"guidance": False}, **physics)
        batch = scene([[10.0, 12.0 - 0.3 - 0.152, math.pi / 2]], [[10.0, 12.0, 0.0]], sizes=(1,), sim=sim)
        replay_order(batch, [c == "1" for c in order])
        out = []
        for _ in order:
            drive(batch, (1.0, 1.0), 1)
            out.append(float(batch.resources[0, 0, 4]))
        return np.array(out)

    untouched = box({"physics": {**POSITIONS["physics"], "rest_only_untouched": True}})
    assert np.allclose(untouched, theirs, atol=0.002)
    assert abs(box(POSITIONS)[6] - theirs[6]) > 0.04


def test_weld_spin_friction_lets_a_carrier_turn():
    # the welded pair's spin friction as JBox2D's passes meet it (sim.physics.weld_spin_friction): an east
    # carrier turns clockwise toward the target area and delivers at step 212-220 (10 seeds; the original
    # 391 median, CarrierTrace: it turns about half as fast as this); without it the robot's own spin
    # friction removes the wheels' couple whole and it takes 1000-1700 steps
    sim = world_config("original", physics={**POSITIONS["physics"], "weld_spin_friction": True})
    assert 0 < carrier_delivery(sim, "east", seed=0, steps=400)
    assert carrier_delivery(world_config("original", **POSITIONS), "east", seed=0, steps=400) == 0
