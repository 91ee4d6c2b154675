"""The evaluator: a generation's genomes -> units of work -> a backend -> fitness per genome.

Build one with :func:`make_evaluator`. The generation's scenario seeds come from the run seed and the
generation number (``seeding.py``), the same for every genome; with ``layouts`` = ``fixed`` every run
starts from the run's one layout instead, and ``evaluate_heldout`` scores genomes on the run's held-out
layouts. The genomes are cut into units (each genome with all its runs) in population order, as many
genomes a unit as fill ``chunk_worlds`` worlds (or ``chunk_genomes``); the cut depends on the config
alone, each unit runs whole on one single-threaded worker, so fitness is bit-for-bit the same with the
serial backend, any number of worker processes, or Ray.
"""

from __future__ import annotations

import os
import sys
import time
import weakref
from collections.abc import Generator, Sequence
from contextlib import closing

import numpy as np
from tqdm import tqdm

from neatm.morph.genes import N_OUTPUTS
from neatm.neat.genome import Genome
from neatm.sim import EpisodeResult, SimConfig, TaskConfig
from neatm.sim.world import Scenario

from .base import GenerationResult
from .config import EvaluatorConfig
from .decoder import GenomeDecoder
from .dispatch import Dispatcher
from .processes import ProcessGroup
from .rollout import TIMING_KEYS, Unit, UnitResult, distinct_scenarios, run_unit
from .seeding import generation_scenarios, heldout_scenarios, scenario_seeds


def usable_cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


class BatchedEvaluator:
    """Scores genomes in batched worlds, decoded by ``decoder``; ``dispatcher`` None runs every unit in
    this process."""

    def __init__(
        self,
        config: EvaluatorConfig,
        task: TaskConfig,
        sim: SimConfig,
        seed: int,
        decoder: GenomeDecoder,
        dispatcher: Dispatcher | None = None,
    ) -> None:
        scenario_seeds(seed, 0, config.runs)  # validates the seed before any worker starts
        self.config, self.task, self.sim, self.seed, self.decoder = config, task, sim, seed, decoder
        self._dispatcher = dispatcher
        self._closed = False
        if dispatcher is not None:
            self._finalizer = weakref.finalize(self, dispatcher.close)

    @property
    def dispatcher(self) -> Dispatcher | None:
        return self._dispatcher

    def worker_pids(self) -> list[int]:
        """Process ids of the live local workers (empty for serial and Ray)."""
        if self._dispatcher is None or not isinstance(self._dispatcher.group, ProcessGroup):
            return []
        return [w.pid for w in self._dispatcher.workers]

    def units(self, genomes: Sequence[Genome], generation: int) -> list[Unit]:
        """A generation's units, each with the generation's scenarios (``seeding.generation_scenarios``)."""
        return self._units(genomes, generation_scenarios(self.config, self.seed, generation))

    def _units(self, genomes: Sequence[Genome], scenarios: list[Scenario]) -> list[Unit]:
        size = self.config.unit_genomes(len(distinct_scenarios(scenarios, self.sim)))
        return [
            Unit(list(genomes[i : i + size]), scenarios, self.task, self.sim, self.decoder)
            for i in range(0, len(genomes), size)
        ]

    def evaluate(self, genomes: list[Genome], generation: int) -> GenerationResult:
        self._check(genomes, generation)
        return self._evaluate(genomes, self.units(genomes, generation), f"generation {generation}")

    def evaluate_heldout(self, genomes: list[Genome]) -> GenerationResult:
        """``genomes`` on the run's ``heldout_layouts`` held-out layouts (``seeding.heldout_scenarios``),
        which no generation is scored on; fitness is the mean over them, episodes one per layout."""
        if self.config.heldout_layouts < 1:
            raise ValueError("evaluate_heldout needs EvaluatorConfig.heldout_layouts >= 1")
        self._check(genomes, 0)
        units = self._units(genomes, heldout_scenarios(self.config, self.seed))
        return self._evaluate(genomes, units, "held-out")

    def _evaluate(self, genomes: list[Genome], units: list[Unit], desc: str) -> GenerationResult:
        if self._closed:
            raise RuntimeError("this evaluator is closed")
        start = time.perf_counter()
        episodes: list[list[EpisodeResult] | None] = [None] * len(genomes)
        timings = dict.fromkeys(TIMING_KEYS, 0.0)
        bar = tqdm(
            total=sum(len(unit.genomes) * len(unit.scenarios) for unit in units),
            desc=desc,
            unit="episode",
            leave=False,
            disable=not (self.config.progress and sys.stderr.isatty()),
        )
        offsets = np.cumsum([0] + [len(unit.genomes) for unit in units])
        # closing(): if anything here fails, the dispatcher stops its workers at once.
        with bar, closing(self._run(units)) as results:
            for index, result in results:
                offset = offsets[index]
                episodes[offset : offset + len(result.episodes)] = result.episodes
                for key in TIMING_KEYS:
                    timings[key] += result.timings[key]
                bar.update(sum(len(runs) for runs in result.episodes))
        fitness = np.array([np.mean([e.fitness for e in runs]) for runs in episodes], dtype=np.float64)
        return GenerationResult(fitness, episodes, time.perf_counter() - start, timings)

    def _run(self, units: list[Unit]) -> Generator[tuple[int, UnitResult]]:
        if self._dispatcher is None:
            return ((index, run_unit(unit)) for index, unit in enumerate(units))
        return self._dispatcher.map_unordered(units)

    @staticmethod
    def _check(genomes: list[Genome], generation: int) -> None:
        if not isinstance(generation, (int, np.integer)) or isinstance(generation, bool) or generation < 0:
            raise ValueError(f"generation must be an integer >= 0, got {generation!r}")
        if not genomes:
            raise ValueError("evaluate() needs at least one genome")
        for genome in genomes:
            if not isinstance(genome, Genome):
                raise TypeError(f"evaluate() takes Genome objects, got {type(genome).__name__}")
            if genome.n_outputs != N_OUTPUTS:
                raise ValueError(
                    f"genome {genome.id} has {genome.n_outputs} outputs; a robot needs {N_OUTPUTS} "
                    "(left and right wheel)"
                )

    def close(self) -> None:
        if not self._closed and self._dispatcher is not None:
            self._finalizer()
        self._closed = True

    def __enter__(self) -> BatchedEvaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_evaluator(
    config: EvaluatorConfig,
    task: TaskConfig,
    sim: SimConfig,
    seed: int,
    decoder: GenomeDecoder,
) -> BatchedEvaluator:
    """The evaluator ``config`` asks for; call ``close()`` (or use it as a context manager) when done.

    ``decoder`` turns genomes into networks and robots: a run builds it with ``GenomeDecoder.for_run``
    from the configs its NEAT operators read too, so evaluation and evolution never disagree.
    """
    if config.backend == "serial":
        return BatchedEvaluator(config, task, sim, seed, decoder)
    if config.backend == "processes":
        group = ProcessGroup(run_unit, config.start_method, preload=["neatm.evaluate.rollout"])
        workers = config.workers or usable_cores()
    else:
        from .ray_backend import RayGroup  # optional extra: imported only when asked for

        group = RayGroup(run_unit, config.ray_address)
        workers = config.workers or group.cluster_cores()
    dispatcher = Dispatcher(group, workers, config.max_retries)
    return BatchedEvaluator(config, task, sim, seed, decoder, dispatcher)
