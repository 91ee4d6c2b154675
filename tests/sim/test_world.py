"""Episodes: placement, collection bookkeeping, the pickup heuristic, results, determinism, failures."""

import math

import numpy as np
import pytest

from neatm.sim import COLLECTED, KHEPERA, PUSHED_OUT, UNCOLLECTED, SimConfig, WorldBatch, task_for
from neatm.sim.physics import PlacementError, place

from ._sim_scenes import drive, scene

PUSH_ONLY = SimConfig().replace(pickup={"guidance": False})
FAR = [18.0, 18.0, 0.0]
NORTH, SOUTH = math.pi / 2, -math.pi / 2


def test_placement_outside_target_without_overlap():
    sim, task = SimConfig(), task_for("exp3")
    resources, robots = place(np.random.default_rng(7), sim, task)
    sides = np.array(sim.arena.resource_sides())[task.resource_sizes()]
    radii = np.concatenate([sides / math.sqrt(2), np.full(len(robots), sim.arena.robot_radius)])
    poses = np.concatenate([resources, robots])
    assert np.all(poses[:, 1] - radii >= sim.arena.target_depth)
    assert np.all(
        (poses[:, :2] - radii[:, None] >= 0) & (poses[:, :2] + radii[:, None] <= sim.arena.arena_size)
    )
    gaps = np.hypot(*(poses[:, None, :2] - poses[None, :, :2]).transpose(2, 0, 1)) - radii[:, None] - radii
    assert np.all(gaps[~np.eye(len(poses), dtype=bool)] > 0)
    assert np.ptp(robots[:, 2]) > 3  # random headings


def test_crowded_arena_refused():
    with pytest.raises(PlacementError):
        place(
            np.random.default_rng(0),
            SimConfig().replace(arena={"arena_size": 3.0, "target_depth": 1.0}),
            task_for("exp3"),
        )


def test_bad_arguments_refused():
    task = task_for("exp1")
    with pytest.raises(ValueError, match="scenarios"):
        WorldBatch([KHEPERA, KHEPERA], [1], task)
    with pytest.raises(ValueError, match="seed"):
        WorldBatch([KHEPERA], [-3], task)
    batch = WorldBatch([KHEPERA], [1], task)
    with pytest.raises(ValueError, match="shape"):
        batch.act(np.zeros((1, 20, 3)))
    with pytest.raises(ValueError, match="within"):
        batch.act(np.full((1, 20, 2), 1.5))
    with pytest.raises(ValueError, match="within"):
        batch.act(np.full((1, 20, 2), np.nan))


def test_collection_and_uncollection():
    # a resource wholly inside the target area is collected; pushed out, it is uncollected (magenta)
    batch = scene([[10.0, 3.5 - 0.2 - 0.152, NORTH]], [[10.0, 3.5, 0.0], FAR], sizes=(0, 0), sim=PUSH_ONLY)
    drive(batch, (0.0, 0.0), 1)
    assert batch.status[0].tolist() == [COLLECTED, UNCOLLECTED]
    assert batch.results()[0].value_collected == 1.0
    drive(batch, (1.0, 1.0), 8)  # 0.35 m: straddling the edge
    assert batch.status[0, 0] == PUSHED_OUT
    assert batch.results()[0].value_collected == 0.0


def test_collected_only_when_wholly_inside():
    batch = scene([[10.0, 4.7, SOUTH]], [[10.0, 4.2 - 0.002, 0.0], FAR], sizes=(0, 0), sim=PUSH_ONLY)
    drive(batch, (0.0, 0.0), 1)
    assert batch.status[0, 0] == UNCOLLECTED  # its top edge is at 4.4
    drive(batch, (1.0, 1.0), 12)  # pushed 0.6 m south
    assert batch.status[0, 0] == COLLECTED


def test_episode_ends_when_everything_is_collected():
    batch = scene([[10.0, 4.7, SOUTH]], [[10.0, 4.298, 0.0]], sizes=(0,), sim=PUSH_ONLY, max_steps=100)
    drive(batch, (1.0, 1.0), 30)
    assert batch.done.all()
    (result,) = batch.results()
    assert result.steps < 30 and result.value_collected == result.value_total == 1.0
    assert result.fitness == pytest.approx(100 + 20 * (1 - result.steps / 100))
    assert result.collected_by == (0,) and result.value_cooperative == 0.0  # pushed, not attached


def test_step_limit_ends_episode():
    batch = WorldBatch([KHEPERA], [3], task_for("exp3", max_steps=5))
    drive(batch, (0.3, 0.3), 7)
    assert batch.done.all() and batch.steps[0] == 5
    (result,) = batch.results()
    assert result.steps == 5 and result.fitness == 0.0 and result.failure is None


def test_attach_guide_and_release():
    """A robot square to a small resource picks it up, the heuristic takes it to the target area,
    and the joint is released once it is collected."""
    batch = scene([[10.0, 6.0 - 0.2 - 0.17, NORTH]], [[10.0, 6.0, 0.0], FAR], sizes=(0, 0))
    drive(batch, (1.0, 1.0), 2)
    assert batch.attached[0, 0] == 0
    for _ in range(400):
        drive(batch, (1.0, 1.0), 1)  # the controller says "forward": the heuristic overrides it
        if batch.status[0, 0] == COLLECTED:
            break
    assert batch.status[0, 0] == COLLECTED
    assert batch.attached[0, 0] == -1
    assert batch.results()[0].collected_by == (1,)


def test_misaligned_robot_does_not_attach():
    # the same contact with the robot 40 degrees off the face normal
    batch = scene([[10.0, 6.0 - 0.2 - 0.2, NORTH + math.radians(40)]], [[10.0, 6.0, 0.0], FAR], sizes=(0, 0))
    drive(batch, (0.0, 0.0), 3)
    assert batch.attached[0, 0] == -1


def test_one_robot_holds_a_medium_resource_two_move_it():
    side = 0.6
    one = scene([[10.0, 7.0 - side / 2 - 0.17, NORTH]], [[10.0, 7.0, 0.0], FAR], sizes=(1, 0))
    drive(one, (0.0, 0.0), 100)
    assert one.attached[0, 0] == 0
    assert np.hypot(*(one.resources[0, 0, :2] - [10.0, 7.0])) < 0.05
    two = scene(
        [[9.85, 7.0 - side / 2 - 0.17, NORTH], [10.15, 7.0 - side / 2 - 0.17, NORTH]],
        [[10.0, 7.0, 0.0], FAR],
        sizes=(1, 0),
    )
    for _ in range(600):
        drive(two, (0.0, 0.0), 1)
        if two.status[0, 0] == COLLECTED:
            break
    result = two.results()[0]
    assert result.collected_by == (2,) and result.value_collected == 2.0 and result.value_cooperative == 2.0
    assert (two.attached[0] == -1).all()


def run_episode(seeds, steps=120):
    batch = WorldBatch([KHEPERA] * len(seeds), seeds, task_for("exp2"))
    rng = np.random.default_rng(5)
    for _ in range(steps):
        batch.observe()
        batch.act(rng.uniform(-1, 1, (len(seeds), 20, 2)))
        batch.step()
    return batch


def test_same_seed_same_episode():
    a, b = run_episode([11, 12]), run_episode([11, 12])
    np.testing.assert_array_equal(a.robots, b.robots)
    np.testing.assert_array_equal(a.observe(), b.observe())
    assert a.results() == b.results()
    assert not np.array_equal(a.robots[0], a.robots[1])  # different seeds, different worlds


def test_non_finite_physics_ends_world_with_failure():
    batch = WorldBatch([KHEPERA, KHEPERA], [1, 2], task_for("exp1"))
    batch.worlds[0].robots[3].force = (math.inf, 0.0)  # as if the solver had blown up
    drive(batch, (0.5, 0.5), 3)
    assert batch.done.tolist() == [True, False]
    first, second = batch.results()
    assert first.failure and "non-finite" in first.failure and first.steps == 1
    assert second.failure is None and second.steps == 3
    obs = batch.observe()
    assert np.isfinite(obs).all()


def test_timings_split_physics_sensing_control():
    batch = WorldBatch([KHEPERA], [4], task_for("exp1"))
    assert batch.timings == {"physics": 0.0, "sensing": 0.0, "control": 0.0}
    batch.observe()
    drive(batch, (0.5, 0.5), 2)
    assert batch.timings["sensing"] > 0 and batch.timings["physics"] > 0 and batch.timings["control"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("experiment", ["exp1", "exp2", "exp3"])
def test_full_length_episodes_stay_sound(experiment):
    """Whole 10,000-step episodes under wandering commands: no failures, nothing escapes the arena."""
    from neatm.sim import MINIMAL

    batch = WorldBatch([KHEPERA, MINIMAL] * 2, [100, 101, 102, 103], task_for(experiment))
    rng = np.random.default_rng(0)
    k = 0
    while not batch.done.all():
        batch.observe()
        if k % 20 == 0:
            commands = rng.uniform(-1, 1, (4, 20, 2))
        batch.act(commands)
        batch.step()
        k += 1
    results = batch.results()
    assert all(r.failure is None for r in results)
    assert all(0 <= r.fitness <= 120 and r.steps <= 10_000 for r in results)
    for positions in (batch.robots[..., :2], batch.resources[..., :2]):
        assert np.all((positions > -0.05) & (positions < 20.05))
    assert np.abs(batch.robots[..., 3:5]).max() <= 0.51
