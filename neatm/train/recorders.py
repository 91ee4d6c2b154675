"""What a training run records, as an ordered list of recorders (EvoTorch's loggers, neat-python's reporters).

The loop evolves; every side effect (files, the checkpoint, MLflow, the console) is a recorder's. Each
event goes to every recorder in list order, and that order is what makes a run resumable without losing
or repeating a generation: on a new best the best-genome files are written (and uploaded), then the
checkpoint is written locally (atomically), then MLflow gets the checkpoint and only then the
generation's metrics, so MLflow's metrics never run ahead of its checkpoint.

To add a recorder, subclass ``Recorder``, override the events it cares about and put it in the list
``recorders()`` builds. A recorder that adds per-generation metrics goes before ``CheckpointRecorder`` and
adds them to ``record.metrics`` (the dict the checkpoint's history holds), so that the checkpoint, MLflow
and the console all see them.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import yaml

from neatm.checkpoint import FILENAME, Checkpoint
from neatm.evaluate import GenomeDecoder
from neatm.evaluate.base import GenerationResult
from neatm.morph.draw import draw_individual
from neatm.morph.genes import SENSOR_CODEC, save_morphology
from neatm.neat.population import Population
from neatm.neat.serialization import save_genome
from neatm.track import MlflowTracker, fitness_curve

from .config import TrainConfig
from .replay import write_replay

#: The files a new best writes into ``best/`` (and MLflow's ``best/`` artifact folder).
BEST_FILES = ("genome.json", "morphology.json", "individual.png")


class Run:
    """One run: its settings, its name, where it writes (its folder and the files in it), how its genomes
    decode."""

    def __init__(
        self,
        config: TrainConfig,
        output_dir: Path,
        sweep: str | None = None,
        tags: dict[str, str] | None = None,
    ) -> None:
        self.config, self.output_dir, self.sweep = config, output_dir, sweep
        #: Tags beside the contract's own (``run_tags``): what the entry point knows of the run.
        self.tags = tags or {}
        self.name = f"{config.experiment}-{config.method}-s{config.seed}"
        self.decoder = GenomeDecoder.for_run(config.neat, config.evaluator)
        self.checkpoint_path, self.config_path = output_dir / FILENAME, output_dir / "config.yaml"
        self.best_dir = output_dir / "best"
        self.curve_path, self.replay_path = output_dir / "fitness_curve.png", output_dir / "replay.gif"


@dataclass
class GenerationRecord:
    """One generation, fully evaluated and told, with the state the checkpoint will hold."""

    generation: int
    population: Population
    result: GenerationResult
    #: This generation's metrics; the same dict is the last entry of ``state.history``.
    metrics: dict[str, float]
    #: Whether ``population.best`` is new this generation (recorders had ``new_best`` already).
    improved: bool
    state: Checkpoint
    #: ``time.perf_counter()`` when the generation began.
    started: float


class Recorder:
    """A recorder's events, each a no-op here. The base class is itself the null recorder that stands in
    for MLflow when tracking is off."""

    def start(self, run: Run, state: Checkpoint, resuming: bool) -> None:
        """Before the first generation of this invocation (``state`` is the checkpoint resumed from)."""

    def new_best(self, run: Run, population: Population, generation: int) -> None:
        """``population.best`` is a new best, found in ``generation`` (before the checkpoint is written)."""

    def generation(self, run: Run, record: GenerationRecord) -> None:
        """A generation is done."""

    def finish(self, run: Run, population: Population, state: Checkpoint, final: Mapping[str, float]) -> None:
        """The run is over (generations done or converged); ``final`` holds the final metrics."""

    def close(self, status: str) -> None:
        """Always called last, also when the run fails (``FINISHED``, ``FAILED`` or ``KILLED``)."""


class RunFiles(Recorder):
    """The run folder: config.yaml, the best genome's files, the fitness curve and the replay GIF."""

    def start(self, run: Run, state: Checkpoint, resuming: bool) -> None:
        run.config_path.write_text(yaml.safe_dump(state.config, sort_keys=False))

    def new_best(self, run: Run, population: Population, generation: int) -> None:
        """best/genome.json, best/morphology.json and best/individual.png (figure 18)."""
        best = population.best
        run.best_dir.mkdir(parents=True, exist_ok=True)
        save_genome(best, run.best_dir / "genome.json", SENSOR_CODEC)
        save_morphology(best, run.best_dir / "morphology.json", name=run.name)
        title = f"generation {generation}, genome {best.id}, fitness {best.fitness:.2f}"
        draw_individual(best, run.best_dir / "individual.png", sim=run.config.sim, title=title)

    def finish(self, run: Run, population: Population, state: Checkpoint, final: Mapping[str, float]) -> None:
        config = run.config
        fitness_curve(
            state.history,
            run.curve_path,
            title=f"{config.experiment} x {config.method}, seed {config.seed}",
            stop_fitness=config.stop_fitness,
        )
        if config.replay.enabled:
            # The last generation's scenarios: the final best scored there, or kept its earlier score.
            write_replay(population.best, config, run.decoder, max(state.generation - 1, 0), run.replay_path)


class CheckpointRecorder(Recorder):
    """The checkpoint after every generation, written atomically."""

    def generation(self, run: Run, record: GenerationRecord) -> None:
        record.state.save(run.checkpoint_path)


class MlflowRecorder(Recorder):
    """The MLflow run: a new one (or the resumed one, its missing generations filled in), the run
    folder's files as artifacts, the metrics of every generation, the final status."""

    def __init__(self, tracker: MlflowTracker) -> None:
        self.tracker = tracker

    def start(self, run: Run, state: Checkpoint, resuming: bool) -> None:
        tracker = self.tracker
        if resuming and state.run_id is not None:
            tracker.reopen(state.run_id, state.generation)
            logged = tracker.logged_generations()
        else:  # a new run, or the resume of a run that had tracking off: its history goes in too
            name = run.config.tracking.run_name or run.name
            tags = {**run.tags, **run_tags(run.config, run.sweep)}
            state.run_id = tracker.start(tags, state.config, run_name=name)
            tracker.log_artifact(run.config_path)
            logged = set()
        for g, metrics in enumerate(state.history):
            if g not in logged:
                tracker.log_metrics(metrics, step=g)

    def new_best(self, run: Run, population: Population, generation: int) -> None:
        for name in BEST_FILES:
            self.tracker.log_artifact(run.best_dir / name, "best")

    def generation(self, run: Run, record: GenerationRecord) -> None:
        self.tracker.log_checkpoint(run.checkpoint_path)
        self.tracker.log_metrics(record.metrics, step=record.generation)

    def finish(self, run: Run, population: Population, state: Checkpoint, final: Mapping[str, float]) -> None:
        if run.config.replay.enabled:
            self.tracker.log_artifact(run.replay_path)
        self.tracker.log_artifact(run.curve_path)
        self.tracker.log_metrics(final, step=state.generation)

    def close(self, status: str) -> None:
        self.tracker.finish(status)


class Console(Recorder):
    """One line when the run starts, one per generation, one at the end."""

    def __init__(self, tracker: MlflowTracker | None = None) -> None:
        self.tracker = tracker  # the start and end lines say where to look in the MLflow UI

    def start(self, run: Run, state: Checkpoint, resuming: bool) -> None:
        config, tracker = run.config, self.tracker
        where = ""
        if tracker is not None:
            where = f" (MLflow run {state.run_id} at {tracker.uri}; {tracker.ui_hint()})"
        what = (
            f"resuming at generation {state.generation} with its checkpoint settings"
            if resuming
            else "starting"
        )
        _print(
            f"neatm.train: {config.experiment} x {config.method}, seed {config.seed}, scale {config.scale}, "
            f"{what}{where}; output in {run.output_dir}"
        )

    def generation(self, run: Run, record: GenerationRecord) -> None:
        m = record.metrics
        _print(
            f"generation {record.generation + 1}/{run.config.generations}: best {m['best_fitness']:.2f} "
            f"mean {m['mean_fitness']:.2f} best-so-far {m['best_so_far']:.2f} "
            f"species {int(m['species_count'])} sensors {m['mean_sensors']:.1f} "
            f"coop {m['coop_share']:.2f} eval {record.result.seconds:.1f}s "
            f"total {time.perf_counter() - record.started:.1f}s"
            + (f" held-out {m['heldout_fitness']:.2f}" if "heldout_fitness" in m else "")
        )

    def finish(self, run: Run, population: Population, state: Checkpoint, final: Mapping[str, float]) -> None:
        _print(
            f"neatm.train: done after {state.generation} generations; best fitness {state.best_fitness:.2f} "
            f"(generation {state.best_generation}){', converged' if state.converged else ''}"
            + (f"; {self.tracker.ui_hint(with_run=True)}" if self.tracker is not None else "")
        )


def _print(line: str) -> None:
    print(line, flush=True)


def run_tags(config: TrainConfig, sweep: str | None) -> dict[str, str]:
    """The contract's tags (docs/INTERFACES.md): experiment, method, seed, morphology, scale, world,
    protocol, sweep."""
    tags = {
        "experiment": config.experiment,
        "method": config.method,
        "seed": str(config.seed),
        "morphology": config.morphology.name,
        "scale": config.scale,
        "world": config.world,
        "protocol": config.protocol,
    }
    if sweep:
        tags["sweep"] = sweep
    return tags


def recorders(tracker: MlflowTracker | None) -> list[Recorder]:
    """A run's recorders, in the order that keeps it resumable (see the module docstring)."""
    mlflow = Recorder() if tracker is None else MlflowRecorder(tracker)
    return [RunFiles(), CheckpointRecorder(), mlflow, Console(tracker)]
