"""One evolution run: config -> population + evaluator -> ask/evaluate/tell -> recorders.

The loop evolves and keeps the run's state (the checkpoint's content); what is written where (files, the
checkpoint, MLflow, the console) is the recorders' (``recorders.py``), called in the order that keeps a
run resumable. A resume logs whatever generations its checkpoint holds that the store lacks.
"""

from __future__ import annotations

import dataclasses
import functools
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from neatm.checkpoint import FILENAME, Checkpoint, CheckpointError
from neatm.evaluate import BatchedEvaluator, make_evaluator
from neatm.morph.population import make_population, population_hooks
from neatm.neat.genome import Genome
from neatm.neat.population import Population
from neatm.neat.serialization import PopulationFileError
from neatm.sim.morphology import MorphologyError, get_morphology
from neatm.track import (
    MlflowTracker,
    episode_summary,
    generation_metrics,
    mean_leader_distance,
    store_exists,
    tracking_uri,
)

from .config import ConfigError, TrainConfig, to_container, to_train_config
from .recorders import GenerationRecord, Recorder, Run, recorders

#: Child of the run seed's SeedSequence that seeds evolution (evaluation is child 1: evaluate/seeding.py).
EVOLUTION_STREAM = 0
#: ``resume=auto``: continue from the output folder's own checkpoint if it has one, else start a new run.
AUTO = "auto"
_RUN_ID = re.compile(r"^[0-9a-f]{32}$")


class Stopped(KeyboardInterrupt):
    """Ctrl-C or a signal stopped the run: its workers are stopped and its MLflow run is marked KILLED.
    The message is the one line to show: the generation it stopped in, what was kept, how to resume."""


def stopped_line(config: TrainConfig, run: Run, generation: int, why: str) -> str:
    """What a stop leaves: the checkpoint on disk (what a resume continues from), and the command."""
    done = Checkpoint.load(run.checkpoint_path).generation if run.checkpoint_path.exists() else 0
    where = f"stopped by {why} in generation {generation + 1}/{config.generations}"
    if done == 0:
        return f"{where}; nothing was kept (no generation completed): start it again with the same command"
    uri = f" tracking.uri={config.tracking.uri}" if config.tracking.enabled and config.tracking.uri else ""
    return (
        f"{where}; kept the checkpoint after generation {done} ({run.checkpoint_path}); resume with: "
        f"python -m neatm.train resume={run.output_dir.resolve()}{uri}"
    )


@dataclass
class TrainResult:
    run_id: str | None
    generations: int
    best_fitness: float
    converged: bool
    output_dir: Path
    checkpoint: Path


def load_resume_checkpoint(resume: str, open_store: Callable[[], MlflowTracker] | None) -> Checkpoint:
    """``resume`` as a checkpoint file, a folder holding one, or an MLflow run id (its checkpoint, from
    the store ``open_store`` opens; None when tracking is off)."""
    path = Path(resume)
    if path.exists():
        return Checkpoint.load(path)
    if _RUN_ID.match(resume):
        if open_store is None:
            raise ConfigError(f"resume={resume} looks like an MLflow run id, but tracking is off")
        return open_store().load_checkpoint(resume)
    raise ConfigError(f"resume={resume!r} is neither an existing checkpoint path nor an MLflow run id")


#: Evaluator settings that say where episodes run, not what they compute (fitness is the same for any
#: backend, worker count or chunking): a resume takes them from its own command line.
PLACEMENT_FIELDS = (
    "backend",
    "workers",
    "chunk_worlds",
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


def train(
    config: TrainConfig,
    output_dir: str | Path,
    *,
    sweep: str | None = None,
    tags: Mapping[str, str] | None = None,
    extra_recorders: Sequence[Recorder] = (),
) -> TrainResult:
    """Run (or, with ``config.resume``, continue) one evolution; returns its outcome.

    ``tags`` are added to the run's MLflow tags (the entry point's ``setup`` and ``command``).
    ``extra_recorders`` get every event after the run's own recorders (tests use one to interrupt a run
    once a generation is fully recorded).
    """
    output_dir = Path(output_dir)
    # Every file the run reads is read before the output folder and the store are made: a bad one
    # refuses the run with one line (ConfigError, CheckpointError) and leaves nothing behind. The store
    # is opened after every check that can refuse the run, unless the run to resume must be looked up
    # in it first; either way it is opened once.
    open_store = functools.cache(functools.partial(MlflowTracker, config.tracking))
    resumed: Checkpoint | None = None
    auto = False
    if config.resume == AUTO:
        # A sweep started again over its own folders: each job goes on from its folder's checkpoint, or
        # starts there if it has none.
        auto = (output_dir / FILENAME).exists()
        config = dataclasses.replace(config, resume=str(output_dir) if auto else None)
    if config.resume is not None:
        uri = tracking_uri(config.tracking)
        if config.tracking.enabled and not Path(config.resume).exists() and not store_exists(uri):
            raise ConfigError(
                f"resume={config.resume}: no MLflow store at {uri} (run from the folder the run started "
                "in, or give its tracking.uri)"
            )
        resumed = load_resume_checkpoint(config.resume, open_store if config.tracking.enabled else None)
        config = resumed_config(resumed, config)
    try:
        get_morphology(config.morphology.name)
    except MorphologyError as e:
        raise ConfigError(f"morphology.name={config.morphology.name}: {e}") from None

    if resumed is None:
        seed = np.random.SeedSequence(config.seed, spawn_key=(EVOLUTION_STREAM,))
        population = make_population(config.method, config.neat, config.morph, config.morphology.name, seed)
        state = Checkpoint(0, to_container(config), population.state_dict(include_config=False))
    else:
        hooks = population_hooks(config.method, config.neat, config.morph)
        try:
            population = Population.from_state(resumed.population, config=config.neat, **hooks)
        except PopulationFileError as e:
            raise CheckpointError(f"resume={config.resume}: its population: {e}") from None
        state = resumed
        state.config = to_container(config)
        if auto and (resumed.converged or resumed.generation >= config.generations):
            # A finished job of a restarted sweep: its files and its MLflow run are left as they are.
            print(
                f"neatm.train: the run in {config.resume} is already finished ({resumed.generation} "
                f"generations, best fitness {resumed.best_fitness:.2f}); nothing to do",
                flush=True,
            )
            return TrainResult(
                resumed.run_id,
                resumed.generation,
                resumed.best_fitness,
                resumed.converged,
                output_dir,
                output_dir / FILENAME,
            )
    output_dir.mkdir(parents=True, exist_ok=True)
    run = Run(config, output_dir, sweep, dict(tags or {}))
    listeners = [*recorders(open_store() if config.tracking.enabled else None), *extra_recorders]

    evaluator = make_evaluator(config.evaluator, config.task, config.sim, config.seed, run.decoder)
    status = "FAILED"
    try:
        for recorder in listeners:
            recorder.start(run, state, resumed is not None)
        while state.generation < config.generations and not state.converged:
            record = run_generation(population, evaluator, state, config)
            if record.improved:
                # before the checkpoint: a resume redoes (and rewrites) a half-recorded generation
                for recorder in listeners:
                    recorder.new_best(run, population, record.generation)
            for recorder in listeners:
                recorder.generation(run, record)
        if not (run.best_dir / "genome.json").exists():  # a resume of a run whose best was never written
            for recorder in listeners:
                recorder.new_best(run, population, state.best_generation)
        final = {
            "final_best_fitness": state.best_fitness,
            "generations": float(state.generation),
            "converged": float(state.converged),
        }
        for recorder in listeners:
            recorder.finish(run, population, state, final)
        status = "FINISHED"
    except KeyboardInterrupt as e:
        status, why = "KILLED", str(e) or "Ctrl-C"  # neatm.train's SIGTERM handler names the signal
        stopped = Stopped(stopped_line(config, run, state.generation, why))
        raise stopped from e
    finally:
        evaluator.close()
        for recorder in listeners:
            recorder.close(status)
    return TrainResult(
        state.run_id, state.generation, state.best_fitness, state.converged, output_dir, run.checkpoint_path
    )


def run_generation(
    population: Population, evaluator: BatchedEvaluator, state: Checkpoint, config: TrainConfig
) -> GenerationRecord:
    """Ask, evaluate, tell; then the run's state after the generation (metrics, best, convergence)."""
    generation = state.generation
    started = time.perf_counter()
    genomes = population.ask()
    result = evaluator.evaluate(genomes, generation)
    population.tell(result.fitness)

    for genome, episodes in zip(genomes, result.episodes, strict=True):
        state.genome_stats[str(genome.id)] = episode_summary(episodes)
    # Only genomes still around keep their figures (an elite carries its score unevaluated).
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
        mean_distance=mean_leader_distance(population.species, population.distance),
    )
    improved = population.best.fitness > state.best_fitness
    if improved:
        state.best_fitness, state.best_generation = float(population.best.fitness), generation
    state.converged = config.stop_fitness is not None and metrics["best_fitness"] >= config.stop_fitness
    if heldout_due(config, generation, state.converged):
        metrics.update(heldout_metrics(evaluator, population.best))
    state.history.append(metrics)
    state.generation = generation + 1
    state.population = population.state_dict(include_config=False)  # the NEAT config is in state.config
    return GenerationRecord(generation, population, result, metrics, improved, state, started)


def heldout_due(config: TrainConfig, generation: int, converged: bool) -> bool:
    """Held-out scoring after every ``heldout_every``-th generation and after the run's last."""
    every, last = config.evaluator.heldout_every, converged or generation + 1 >= config.generations
    return config.evaluator.heldout_layouts > 0 and (last or (every > 0 and (generation + 1) % every == 0))


def heldout_metrics(evaluator: BatchedEvaluator, best: Genome) -> dict[str, float]:
    """The best genome on the run's held-out layouts: ``heldout_fitness`` (mean) and its spread."""
    result = evaluator.evaluate_heldout([best])
    (runs,) = result.episodes
    spread = np.array([e.fitness for e in runs]).std()
    return {"heldout_fitness": float(result.fitness[0]), "heldout_fitness_std": float(spread)}
