"""A run's episodes replayed: the GIF a run stores, and what ``python -m neatm.replay --run`` shows.

A replay takes its scenario from where the evaluator takes it (``seeding.generation_scenarios`` or
``heldout_scenarios``), its world and task from the run's config and its network from the run's decoder,
so the picture shows the episode that was scored, from the layout it was scored on.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from neatm import replay
from neatm.checkpoint import FILENAME, Checkpoint
from neatm.evaluate.decoder import GenomeDecoder
from neatm.evaluate.rollout import genome_commands
from neatm.evaluate.seeding import generation_scenarios, heldout_scenarios
from neatm.neat.genome import Genome
from neatm.sim.world import Scenario, Snapshot, WorldBatch

from .config import ConfigError, TrainConfig, to_train_config

CONFIG_FILE = "config.yaml"


def load_run(path: str | Path) -> tuple[TrainConfig, int | None]:
    """A run's config and the generations it completed (None when only its config.yaml is there), from
    its folder, its checkpoint or its config.yaml."""
    path = Path(path)
    if path.is_dir():
        path = path / FILENAME if (path / FILENAME).exists() else path / CONFIG_FILE
    if not path.exists():
        raise ConfigError(f"{path}: no such run file (give a run folder, its {FILENAME} or {CONFIG_FILE})")
    if path.suffix == ".json":
        checkpoint = Checkpoint.load(path)
        return to_train_config(checkpoint.config), checkpoint.generation
    return to_train_config(yaml.safe_load(path.read_text())), None


def run_decoder(config: TrainConfig) -> GenomeDecoder:
    """How the run decodes its genomes (the evaluator's decoder)."""
    return GenomeDecoder.for_run(config.neat, config.evaluator)


def run_scenario(config: TrainConfig, generation: int, index: int = 0, heldout: bool = False) -> Scenario:
    """The ``index``-th scenario ``generation`` was scored on, or the run's ``index``-th held-out one."""
    scenarios = (
        heldout_scenarios(config.evaluator, config.seed)
        if heldout
        else generation_scenarios(config.evaluator, config.seed, generation)
    )
    if not 0 <= index < len(scenarios):
        what = "held-out layouts" if heldout else f"scenarios in generation {generation}"
        raise ConfigError(f"scenario {index}: the run has {len(scenarios)} {what}")
    return scenarios[index]


def replay_episode(
    genome: Genome,
    config: TrainConfig,
    decoder: GenomeDecoder,
    scenario: Scenario,
    steps: int | None = None,
    every: int = 1,
) -> tuple[list[Snapshot], WorldBatch]:
    """``genome`` driving every robot in ``scenario`` of the run's world and task, as the evaluator ran it."""
    morphology, commands = genome_commands(genome, decoder)
    return replay.run_episode(morphology, scenario, commands, config.task, config.sim, steps, every)


def write_replay(
    genome: Genome, config: TrainConfig, decoder: GenomeDecoder, generation: int, path: str | Path
) -> Path:
    """Render ``genome`` in the first scenario of ``generation`` to an animated GIF at ``path``."""
    shown = config.replay
    scenario = run_scenario(config, generation)
    snapshots, _ = replay_episode(genome, config, decoder, scenario, shown.steps, shown.every)
    label = f"{config.experiment} x {config.method}, seed {config.seed}: generation {generation} best"
    return replay.render(snapshots, config.sim, Path(path), shown.scale, label=label)
