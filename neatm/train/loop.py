"""One evolution run: config -> population + evaluator + tracker -> ask/evaluate/tell/log/checkpoint.

The loop owns the order of side effects that makes a run resumable without losing or repeating a
generation: after ``tell``, a new best is written, then the checkpoint locally (atomically), then it
is copied to MLflow, then the generation's metrics are logged. MLflow's metrics therefore never run
ahead of its checkpoint, and a resume logs whatever generations its checkpoint holds that the store
lacks.
"""

from __future__ import annotations

import dataclasses
import re
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from neatm.checkpoint import FILENAME, Checkpoint, CheckpointError
from neatm.evaluate import GenomeDecoder, make_evaluator
from neatm.morph.draw import draw_individual
from neatm.morph.genes import SENSOR_CODEC, save_morphology
from neatm.morph.population import make_population, population_hooks
from neatm.neat.population import Population
from neatm.neat.serialization import save_genome
from neatm.sim.morphology import get_morphology
from neatm.track import MlflowTracker, episode_summary, fitness_curve, generation_metrics

from .config import ConfigError, TrainConfig, to_container, to_train_config
from .replay import write_replay

#: Child of the run seed's SeedSequence that seeds evolution (evaluation is child 1: evaluate/seeding.py).
EVOLUTION_STREAM = 0
_RUN_ID = re.compile(r"^[0-9a-f]{32}$")


@dataclass
class TrainResult:
    run_id: str | None
    generations: int
    best_fitness: float
    converged: bool
    output_dir: Path
    checkpoint: Path


def run_tags(config: TrainConfig, sweep: str | None) -> dict[str, str]:
    """The contract's tags (docs/INTERFACES.md): experiment, method, seed, morphology, scale, sweep."""
    tags = {
        "experiment": config.experiment,
        "method": config.method,
        "seed": str(config.seed),
        "morphology": config.morphology.name,
        "scale": config.scale,
    }
    if sweep:
        tags["sweep"] = sweep
    return tags


def load_resume_checkpoint(resume: str, tracker: MlflowTracker | None) -> Checkpoint:
    """``resume`` as a checkpoint file, a folder holding one, or an MLflow run id (its checkpoint)."""
    path = Path(resume)
    if path.exists():
        return Checkpoint.load(path)
    if _RUN_ID.match(resume):
        if tracker is None:
            raise ConfigError(f"resume={resume} looks like an MLflow run id, but tracking is off")
        with tempfile.TemporaryDirectory() as tmp:
            try:
                local = tracker.download_artifact(resume, f"checkpoint/{FILENAME}", tmp)
            except Exception as e:
                raise CheckpointError(f"MLflow run {resume} has no checkpoint artifact: {e}") from None
            return Checkpoint.load(local)
    raise ConfigError(f"resume={resume!r} is neither an existing checkpoint path nor an MLflow run id")


#: Evaluator settings that say where episodes run, not what they compute (fitness is the same for any
#: backend, worker count or chunking): a resume takes them from its own command line.
PLACEMENT_FIELDS = (
    "backend",
    "workers",
    "chunk_genomes",
    "max_retries",
    "progress",
    "start_method",
    "ray_address",
)


def resumed_config(checkpoint: Checkpoint, invocation: TrainConfig) -> TrainConfig:
    """The checkpoint's run configuration, with where it runs and reports (evaluator placement,
    tracking) from this invocation; everything that shapes the results stays the checkpoint's."""
    stored = to_train_config(checkpoint.config)
    placement = {name: getattr(invocation.evaluator, name) for name in PLACEMENT_FIELDS}
    stored.evaluator = dataclasses.replace(stored.evaluator, **placement)
    stored.tracking, stored.resume = invocation.tracking, invocation.resume
    return stored


def _print(line: str) -> None:
    print(line, flush=True)


class Run:
    """Where one run writes (its folder, checkpoint and tracker), how it decodes genomes, and what it
    writes for a new best."""

    def __init__(self, config: TrainConfig, output_dir: Path, tracker: MlflowTracker | None):
        self.config, self.output_dir, self.tracker = config, output_dir, tracker
        self.decoder = GenomeDecoder.for_run(config.neat, config.evaluator)
        self.checkpoint_path = output_dir / FILENAME

    def write_best(self, population: Population, generation: int) -> None:
        """best/genome.json, best/morphology.json and best/individual.png (figure 18), logged to MLflow."""
        best = population.best
        folder = self.output_dir / "best"
        folder.mkdir(parents=True, exist_ok=True)
        save_genome(best, folder / "genome.json", SENSOR_CODEC)
        name = f"{self.config.experiment}-{self.config.method}-s{self.config.seed}"
        save_morphology(best, folder / "morphology.json", name=name)
        title = f"generation {generation}, genome {best.id}, fitness {best.fitness:.2f}"
        draw_individual(best, folder / "individual.png", sim=self.config.sim, title=title)
        if self.tracker is not None:
            for name in ("genome.json", "morphology.json", "individual.png"):
                self.tracker.log_artifact(folder / name, "best")


def train(
    config: TrainConfig,
    output_dir: str | Path,
    *,
    sweep: str | None = None,
    on_generation: Callable[[int], None] | None = None,
) -> TrainResult:
    """Run (or, with ``config.resume``, continue) one evolution; returns its outcome.

    ``on_generation(generation)`` is called after each generation is fully recorded (tests use it to
    interrupt a run at a known point).
    """
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    # The tracker (which creates the store) comes after every check that can refuse the run, unless
    # the run to resume must be looked up in the store.
    tracker = None
    resumed: Checkpoint | None = None
    if config.resume is not None:
        if config.tracking.enabled and not Path(config.resume).exists():
            tracker = MlflowTracker(config.tracking)
        resumed = load_resume_checkpoint(config.resume, tracker)
        config = resumed_config(resumed, config)
    get_morphology(config.morphology.name)  # a missing or malformed file fails before any work

    hooks = population_hooks(config.method, config.neat, config.morph)
    if resumed is None:
        seed = np.random.SeedSequence(config.seed, spawn_key=(EVOLUTION_STREAM,))
        population = make_population(config.method, config.neat, config.morph, config.morphology.name, seed)
        state = Checkpoint(0, to_container(config), population.state_dict())
    else:
        population = Population.from_state(resumed.population, **hooks)
        state = resumed
        state.config = to_container(config)
    if tracker is None and config.tracking.enabled:
        tracker = MlflowTracker(config.tracking)
    run = Run(config, output_dir, tracker)

    evaluator = make_evaluator(config.evaluator, config.task, config.sim, config.seed, run.decoder)
    status = "FAILED"
    try:
        start_tracking(run, state, resumed is not None, sweep)
        while state.generation < config.generations and not state.converged:
            generation = state.generation
            started = time.perf_counter()
            genomes = population.ask()
            result = evaluator.evaluate(genomes, generation)
            population.tell(result.fitness)

            for genome, episodes in zip(genomes, result.episodes, strict=True):
                state.genome_stats[str(genome.id)] = episode_summary(episodes)
            keep = {str(g.id) for g in population.genomes} | {str(population.best.id)}
            state.genome_stats = {k: v for k, v in state.genome_stats.items() if k in keep}
            leader = max(population.genomes, key=lambda g: g.fitness)
            metrics = generation_metrics(
                population.genomes,
                result,
                state.genome_stats[str(leader.id)],
                best_so_far=state.best_fitness,
                species_count=len(population.species),
                compat_threshold=population.threshold,
            )
            improved = population.best.fitness > state.best_fitness
            if improved:
                state.best_fitness, state.best_generation = float(population.best.fitness), generation
            state.converged = (
                config.stop_fitness is not None and metrics["best_fitness"] >= config.stop_fitness
            )
            state.history.append(metrics)
            state.generation = generation + 1
            state.population = population.state_dict()
            if improved:  # before the checkpoint: a resume redoes (and rewrites) a half-recorded one
                run.write_best(population, generation)
            state.save(run.checkpoint_path)
            if tracker is not None:
                tracker.log_artifact(run.checkpoint_path, "checkpoint")
                tracker.log_metrics(metrics, step=generation)
            _print(
                f"generation {generation + 1}/{config.generations}: best {metrics['best_fitness']:.2f} "
                f"mean {metrics['mean_fitness']:.2f} best-so-far {metrics['best_so_far']:.2f} "
                f"species {int(metrics['species_count'])} sensors {metrics['mean_sensors']:.1f} "
                f"coop {metrics['coop_share']:.2f} eval {result.seconds:.1f}s "
                f"total {time.perf_counter() - started:.1f}s"
            )
            if on_generation is not None:
                on_generation(generation)
        finish(run, population, state)
        status = "FINISHED"
    except KeyboardInterrupt:
        status = "KILLED"
        raise
    finally:
        evaluator.close()
        if tracker is not None:
            tracker.finish(status)
    return TrainResult(
        state.run_id, state.generation, state.best_fitness, state.converged, output_dir, run.checkpoint_path
    )


def start_tracking(run: Run, state: Checkpoint, resuming: bool, sweep: str | None) -> None:
    """Write config.yaml; open the MLflow run (a new one, or the resumed one with its gaps filled)."""
    config, tracker = run.config, run.tracker
    (run.output_dir / "config.yaml").write_text(yaml.safe_dump(state.config, sort_keys=False))
    if tracker is not None:
        if resuming and state.run_id is not None:
            tracker.reopen(state.run_id)
            logged = tracker.logged_generations()
        else:  # a new run, or the resume of a run that had tracking off: its history goes in too
            name = config.tracking.run_name or f"{config.experiment}-{config.method}-s{config.seed}"
            state.run_id = tracker.start(run_tags(config, sweep), state.config, run_name=name)
            tracker.log_artifact(run.output_dir / "config.yaml")
            logged = set()
        for g, metrics in enumerate(state.history):
            if g not in logged:
                tracker.log_metrics(metrics, step=g)
    where = f" (MLflow run {state.run_id} at {tracker.uri})" if tracker is not None else ""
    what = (
        f"resuming at generation {state.generation} with its checkpoint settings" if resuming else "starting"
    )
    _print(
        f"neatm.train: {config.experiment} x {config.method}, seed {config.seed}, scale {config.scale}, "
        f"{what}{where}; output in {run.output_dir}"
    )


def finish(run: Run, population: Population, state: Checkpoint) -> None:
    """The end of a run: fitness curve, replay GIF of the final best, final metrics."""
    config, tracker = run.config, run.tracker
    if not (run.output_dir / "best" / "genome.json").exists():
        run.write_best(population, state.best_generation)  # a resume of a run whose best was never written
    curve = fitness_curve(
        state.history,
        run.output_dir / "fitness_curve.png",
        title=f"{config.experiment} x {config.method}, seed {config.seed}",
        stop_fitness=config.stop_fitness,
    )
    if config.replay.enabled:
        # The last generation's scenarios: the final best scored there, or kept its earlier score.
        gif = write_replay(
            population.best, config, run.decoder, max(state.generation - 1, 0), run.output_dir / "replay.gif"
        )
        if tracker is not None:
            tracker.log_artifact(gif)
    final = {
        "final_best_fitness": state.best_fitness,
        "generations": float(state.generation),
        "converged": float(state.converged),
    }
    if tracker is not None:
        tracker.log_artifact(curve)
        tracker.log_metrics(final, step=state.generation)
    _print(
        f"neatm.train: done after {state.generation} generations; best fitness {state.best_fitness:.2f} "
        f"(generation {state.best_generation}){', converged' if state.converged else ''}"
    )
