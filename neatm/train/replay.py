"""The replay GIF a run stores: the final best genome in one of the last generation's scenarios.

The episode is ``python -m neatm.replay``'s, the genome decoded by the run's decoder and placed by the
generation's scenario seed, so the picture shows what was scored.
"""

from __future__ import annotations

from pathlib import Path

from neatm import replay
from neatm.evaluate.decoder import GenomeDecoder
from neatm.evaluate.rollout import genome_commands
from neatm.evaluate.seeding import scenario_seeds
from neatm.neat.genome import Genome

from .config import TrainConfig


def write_replay(
    genome: Genome, config: TrainConfig, decoder: GenomeDecoder, generation: int, path: str | Path
) -> Path:
    """Render ``genome`` in the first scenario of ``generation`` to an animated GIF at ``path``."""
    seed = scenario_seeds(config.seed, generation, config.evaluator.runs)[0]
    shown = config.replay
    morphology, commands = genome_commands(genome, decoder)
    snapshots, _ = replay.run_episode(
        morphology, seed, commands, config.task, config.sim, shown.steps, shown.every
    )
    label = f"{config.experiment} x {config.method}, seed {config.seed}: generation {generation} best"
    return replay.render(snapshots, config.sim, Path(path), shown.scale, label=label)
