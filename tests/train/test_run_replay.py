"""A run's replay is the episode it scored: the same scenario (layout included), world, task and decoder."""

from __future__ import annotations

import numpy as np
import pytest

from neatm import replay
from neatm.evaluate import make_evaluator
from neatm.evaluate.rollout import distinct_runs, drive, unit_worlds
from neatm.evaluate.seeding import layout_seed
from neatm.morph.population import make_population
from neatm.sim.world import start_layout
from neatm.train import train
from neatm.train.replay import load_run, replay_episode, run_decoder, run_scenario

from .helpers import TINY, train_config

#: protocol=original scores every run from the run's one layout (evaluator.layouts: fixed).
FIXED = ["+experiment=exp1", "method=neat", "setup=original", *TINY, "task.max_steps=120"]


def scored_steps(config, genome, generation):
    """Every step's poses of the first world the evaluator scored ``genome`` in, and its episodes."""
    decoder = run_decoder(config)
    with make_evaluator(config.evaluator, config.task, config.sim, config.seed, decoder) as evaluator:
        (unit,) = evaluator.units([genome], generation)
        episodes = evaluator.evaluate([genome], generation).episodes[0]
    network, morphologies = decoder.decode([genome])
    worlds = unit_worlds(unit, morphologies, distinct_runs(unit))
    poses = [worlds.snapshot(0)]
    drive(worlds, network, on_step=lambda: poses.append(worlds.snapshot(0)))
    return poses, episodes


def test_the_replay_of_a_fixed_layout_run_is_its_scored_episode_step_for_step():
    config = train_config(*FIXED)
    assert config.evaluator.layouts == "fixed"
    population = make_population(config.method, config.neat, config.morph, config.morphology.name, 1)
    genome, generation = population.ask()[0], 2
    scored, episodes = scored_steps(config, genome, generation)
    scenario = run_scenario(config, generation)
    shown, batch = replay_episode(genome, config, run_decoder(config), scenario)
    # it starts from the run's one layout, not from the layout its own seed would place
    resources, robots = start_layout(layout_seed(config.seed), config.sim, config.task)
    np.testing.assert_array_equal(shown[0].robots, robots)
    np.testing.assert_array_equal(shown[0].resources, resources)
    own = start_layout(scenario.seed, config.sim, config.task)[1]
    assert not np.array_equal(own, robots)
    assert len(shown) == len(scored) == config.task.max_steps + 1
    for a, b in zip(shown, scored, strict=True):
        np.testing.assert_array_equal(a.robots, b.robots)
        np.testing.assert_array_equal(a.resources, b.resources)
        np.testing.assert_array_equal(a.attached, b.attached)
    assert batch.results() == [episodes[0]]


def test_the_replay_command_line_replays_a_run_as_it_was_scored(in_tmp, capsys):
    config = train_config(*FIXED, "generations=2")
    result = train(config, in_tmp / "run")
    stored, done = load_run(in_tmp / "run")
    assert done == 2 and stored.sim == config.sim and stored.neat.sigmoid_slope == 4.9
    out = in_tmp / "shown.png"
    # a genome inside its run's folder is replayed as --run of that folder
    for argv in (
        ["--run", str(result.output_dir)],
        ["--genome", str(result.output_dir / "best/genome.json")],
    ):
        replay.main([*argv, "--steps", "5", "--out", str(out)])
        line = capsys.readouterr().out
        assert (
            "world original" in line and f"generation 1, scenario seed {run_scenario(stored, 1).seed}" in line
        )
    replay.main(["--run", str(result.output_dir), "--heldout", "--scenario", "1", "--out", str(out)])
    assert "held-out scenario" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        replay.main(["--run", str(result.output_dir), "--world", "report", "--out", str(out)])
    assert "drop --world" in capsys.readouterr().err
