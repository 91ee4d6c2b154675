"""The replay GIF a run stores: the final best genome in one of the last generation's scenarios.

The episode is ``python -m neatm.replay``'s, driven by ``genome_commands`` with the run's network
settings and the generation's scenario seed, so the picture shows what was scored.
"""

from __future__ import annotations

from pathlib import Path

from neatm import replay
from neatm.evaluate.rollout import genome_commands
from neatm.evaluate.seeding import scenario_seeds
from neatm.morph.genes import morphology_of
from neatm.neat.genome import Genome

from .config import TrainConfig


def write_replay(genome: Genome, config: TrainConfig, generation: int, path: str | Path) -> Path:
    """Render ``genome`` in the first scenario of ``generation`` to an animated GIF at ``path``."""
    seed = scenario_seeds(config.seed, generation, config.evaluator.runs)[0]
    evaluator, shown = config.evaluator, config.replay
    commands = genome_commands(
        genome, config.neat.activation_cycles, config.neat.sigmoid_slope, evaluator.stateful
    )
    snapshots, _ = replay.run_episode(
        morphology_of(genome), seed, commands, config.task, config.sim, shown.steps, shown.every
    )
    return replay.render(snapshots, config.sim, Path(path), shown.scale)
