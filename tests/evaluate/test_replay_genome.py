"""Replaying a saved genome shows the episode the evaluator scored."""

from __future__ import annotations

from neatm import replay
from neatm.evaluate import EvaluatorConfig, make_evaluator, scenario_seeds
from neatm.evaluate.rollout import genome_commands
from neatm.morph import SENSOR_CODEC, morphology_of
from neatm.neat.serialization import save_genome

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


def test_replay_command_line_takes_a_saved_genome(genomes, tmp_path, capsys):
    path = tmp_path / "genome.json"
    save_genome(genomes[0], path, SENSOR_CODEC)
    out = tmp_path / "last.png"
    replay.main(["--genome", str(path), "--seed", "2", "--steps", "5", "--out", str(out)])
    assert out.stat().st_size > 0
    assert "5 steps" in capsys.readouterr().out
