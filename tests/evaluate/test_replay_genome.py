"""Replaying a saved genome shows the episode the evaluator scored."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from neatm import replay
from neatm.evaluate import EvaluatorConfig, GenomeDecoder, make_evaluator, scenario_seeds
from neatm.evaluate.rollout import genome_commands
from neatm.morph import SENSOR_CODEC, morphology_of
from neatm.neat import NEATConfig
from neatm.neat.serialization import save_genome
from neatm.sim import task_for
from neatm.sim.presets import world_config

from .evaluate_scene import DECODER, SIM, TASK


def test_replay_of_a_genome_is_the_scored_episode(genomes):
    genome = genomes[4]
    config = EvaluatorConfig(backend="serial", runs=2, progress=False)
    with make_evaluator(config, TASK, SIM, 11, DECODER) as evaluator:
        scored = evaluator.evaluate([genome], 5).episodes[0]
    for seed, episode in zip(scenario_seeds(11, 5, 2), scored, strict=True):
        morphology, commands = genome_commands(genome, DECODER)
        assert morphology == morphology_of(genome)
        _, batch = replay.run_episode(morphology, seed, commands, TASK, SIM)
        assert batch.results() == [episode]


def test_a_genome_scored_beside_others_replays_as_scored(monkeypatch):
    """Genomes of evolved size scored 5 at a time, 5 runs each, in experiment 1's world=report for 2,000
    steps, each run then replayed alone: every episode is the scored one. (Before the networks' agent
    padding, neatm.nn.batched, 14 of these 25 replays drifted from their scored episodes.)"""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from evaluator import population  # the benchmark's genomes: evolved size, random morphologies

    task = dataclasses.replace(task_for("exp1"), max_steps=2000)
    sim, decoder, genomes = (
        world_config("report"),
        GenomeDecoder.for_run(NEATConfig(), EvaluatorConfig()),
        population(5, 3),
    )
    config = EvaluatorConfig(backend="serial", runs=5, chunk_genomes=5, progress=False)
    with make_evaluator(config, task, sim, 11, decoder) as evaluator:
        scored = evaluator.evaluate(genomes, 2).episodes
    for genome, episodes in zip(genomes, scored, strict=True):
        morphology, commands = genome_commands(genome, decoder)
        for seed, episode in zip(scenario_seeds(11, 2, 5), episodes, strict=True):
            assert replay.run_episode(morphology, seed, commands, task, sim)[1].results() == [episode]


def test_replay_command_line_takes_a_saved_genome(genomes, tmp_path, capsys):
    path = tmp_path / "genome.json"
    save_genome(genomes[0], path, SENSOR_CODEC)
    out = tmp_path / "last.png"
    replay.main(["--genome", str(path), "--seed", "2", "--steps", "5", "--out", str(out)])
    assert out.stat().st_size > 0
    assert "5 steps" in capsys.readouterr().out
