"""Evaluator throughput: one exp2 generation, serial and on 2 worker processes, against a naive evaluator.

The generation: 100 genomes of evolved size (8-12 inputs with random sensor morphologies, 5-10 hidden
nodes, 30-60 links, grown as in ``benchmarks/activation.py``) x 5 runs x 20 robots, ``--steps`` control
steps per episode (the report's 10,000 would take hours; the projection below scales up). Printed:
episodes per second serial and with 2 workers (and the check that both give the same fitness), the
share of time in physics, sensing, control, activation and the rest, the peak memory of each worker,
the projected wall time of one report-scale generation (500 episodes x 10,000 steps) and of 250 of them
on this machine, and the naive evaluator's speed per core.

The naive evaluator (here only, for comparison): one world at a time (a one-world WorldBatch, so the
physics, heuristic and bookkeeping are the same code), one network at a time (the reference activation
of that world's genome on its 20 robots), sensing by pymunk queries with the same exact cone rule as the
compiled kernel (checked: the readings agree).

    python benchmarks/evaluator.py [--population 100] [--runs 5] [--steps 500] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import psutil
from activation import evolved_genome  # the sibling benchmark's genomes of evolved size
from naive_sensing import isolate_robots, pymunk_observe

from neatm.evaluate import EvaluatorConfig, GenomeDecoder, make_evaluator, scenario_seeds
from neatm.evaluate.rollout import TIMING_KEYS, single_threaded
from neatm.morph import morphology_of, with_morphology
from neatm.neat import InnovationTable, NEATConfig, ReproductionContext
from neatm.neat.activation import activate
from neatm.sim import Morphology, Sensor, SensorType, SimConfig, TaskConfig, WorldBatch, task_for

REPORT_STEPS = 10_000  # table 12
REPORT_EPISODES = 500  # 100 genomes x 5 runs (section 4.3)
REPORT_GENERATIONS = 250  # table 12


def population(n: int, seed: int) -> list:
    """Genomes of evolved size, each with a random morphology of as many sensors as it has inputs."""
    rng = np.random.default_rng(seed)
    ids = iter(range(n * 1000))
    ctx = ReproductionContext(rng, InnovationTable(1000, 1000), NEATConfig(), 0, lambda: next(ids))
    genomes = []
    for i in range(n):
        n_inputs = int(rng.integers(8, 13))
        genome = evolved_genome(ctx, n_inputs, int(rng.integers(5, 11)), int(rng.integers(30, 61)))
        sensors = [
            Sensor(
                SensorType.IR if rng.random() < 0.5 else SensorType.ULTRASONIC,
                float(rng.uniform(-math.pi, math.pi)),
                float(rng.uniform(-math.pi / 2, math.pi / 2)),
            )
            for _ in range(n_inputs - 1)
        ]
        genome = with_morphology(genome, Morphology(tuple(sensors), name=f"random-{i}"))
        genome.id = i
        genomes.append(genome)
    return genomes


def naive_world(genome, seed: int, task: TaskConfig, sim: SimConfig) -> WorldBatch:
    batch = WorldBatch([morphology_of(genome)], [seed], task, sim)
    isolate_robots(batch.worlds[0])
    return batch


def naive_run(genome, seed: int, task: TaskConfig, sim: SimConfig) -> int:
    """One episode, one world, one network: returns the control steps it took."""
    batch, morphology = naive_world(genome, seed, task, sim), morphology_of(genome)
    while not batch.done.all():
        outputs, _ = activate(genome, pymunk_observe(batch.worlds[0].space, batch.robots[0], morphology, sim))
        batch.act((2.0 * outputs - 1.0)[None])
        batch.step()
    return int(batch.steps[0])


def naive_sensing_error(genome, seed: int, task: TaskConfig, sim: SimConfig, steps: int = 20) -> float:
    """Largest difference between the naive readings and the compiled kernel's, over a few steps."""
    batch, morphology = naive_world(genome, seed, task, sim), morphology_of(genome)
    rng = np.random.default_rng(seed)
    error = 0.0
    for _ in range(steps):
        naive = pymunk_observe(batch.worlds[0].space, batch.robots[0], morphology, sim)
        error = max(error, float(np.abs(naive - batch.observe()[0]).max()))
        batch.act(rng.uniform(-1.0, 1.0, (1, task.n_robots, 2)))
        batch.step()
    return error


def peak_rss_mib(pid: int) -> float:
    """Peak resident memory of a live process (Linux VmHWM)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return math.nan


def timed_generation(config: EvaluatorConfig, genomes, task, sim, seed: int):
    """A warm-up generation (starts workers, loads compiled kernels), then the timed one.

    Returns the result, its wall time, this process's CPU time (all of it, for the serial backend), each
    worker's CPU time and peak memory.
    """
    with make_evaluator(config, task, sim, seed, GenomeDecoder.for_run(NEATConfig(), config)) as evaluator:
        evaluator.evaluate(genomes[: 2 * config.chunk_genomes], 0)
        workers = [psutil.Process(pid) for pid in evaluator.worker_pids()]
        before = [sum(w.cpu_times()[:2]) for w in workers]
        wall, cpu = time.perf_counter(), time.process_time()
        result = evaluator.evaluate(genomes, 1)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        worker_cpu = [sum(w.cpu_times()[:2]) - b for w, b in zip(workers, before, strict=True)]
        memory = [peak_rss_mib(w.pid) for w in workers]
    return result, wall, cpu, worker_cpu, memory


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--naive-genomes", type=int, default=1, help="genomes (x runs) the naive loop runs")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    task, sim = task_for("exp2", max_steps=args.steps), SimConfig()
    genomes = population(args.population, args.seed)
    episodes = args.population * args.runs
    inputs = [g.n_inputs for g in genomes]
    print(
        f"exp2 generation: {args.population} genomes x {args.runs} runs x {task.n_robots} robots, "
        f"{args.steps} steps per episode; genomes with {min(inputs)}-{max(inputs)} inputs"
    )

    base = EvaluatorConfig(runs=args.runs, progress=False)
    serial, serial_wall, serial_cpu, _, _ = timed_generation(
        replace(base, backend="serial"), genomes, task, sim, args.seed
    )
    parallel, parallel_wall, _, worker_cpu, memory = timed_generation(
        replace(base, backend="processes", workers=args.workers), genomes, task, sim, args.seed
    )
    world_steps = sum(e.steps for runs in serial.episodes for e in runs)
    same = np.array_equal(serial.fitness, parallel.fitness) and serial.episodes == parallel.episodes
    speedup = serial_wall / parallel_wall
    print(f"serial:    {episodes / serial_wall:7.2f} episodes/s ({serial_wall:.1f} s)")
    print(
        f"{args.workers} workers: {episodes / parallel_wall:7.2f} episodes/s ({parallel_wall:.1f} s), "
        f"speedup {speedup:.2f}x; fitness identical to serial: {same}"
    )
    # What the wall clock would show with the cores to ourselves: the busiest worker's CPU time.
    print(
        f"    workers' CPU time {' + '.join(f'{c:.1f}' for c in worker_cpu)} s vs serial {serial_cpu:.1f} s: "
        f"speedup bound by the busiest worker {serial_cpu / max(worker_cpu):.2f}x (wall-clock figures "
        "above depend on what else runs on the machine)"
    )

    total = sum(serial.timings.values())
    shares = {key: serial.timings[key] / total for key in TIMING_KEYS}
    print("time shares (serial): " + ", ".join(f"{k} {100 * v:.1f} %" for k, v in shares.items()))
    stepping = total - serial.timings["other"]
    steady = {key: serial.timings[key] / stepping for key in TIMING_KEYS if key != "other"}
    print(
        "    per control step, set-up excluded (a report-scale episode's set-up is < 1 % of it): "
        + ", ".join(f"{k} {100 * v:.1f} %" for k, v in steady.items())
    )
    print(
        f"    per control step of one world: {1e6 * stepping / world_steps:.0f} us stepping, "
        f"{1e3 * serial.timings['other'] / episodes:.1f} ms per episode for networks and world set-up"
    )
    print("peak memory per worker: " + ", ".join(f"{m:.0f} MiB" for m in memory))

    # Report scale: the per-step part grows with the steps, the set-up part with the episodes.
    serial_report = (stepping * REPORT_STEPS / args.steps + serial.timings["other"]) * (
        REPORT_EPISODES / episodes
    )
    generation_minutes = serial_report / speedup / 60
    print(
        f"projected report-scale generation ({REPORT_EPISODES} episodes x {REPORT_STEPS} steps, every "
        f"episode to the step limit): {serial_report / 60:.1f} min serial, {generation_minutes:.1f} min "
        f"on {args.workers} workers; {REPORT_GENERATIONS} generations: "
        f"{REPORT_GENERATIONS * generation_minutes / 60:.1f} h"
    )
    # The same from CPU time: what the machine would do with nobody else on it.
    core_minutes = serial_report * (serial_cpu / serial_wall) / 60
    print(
        f"    from CPU time (an idle machine): {core_minutes:.1f} core-minutes per generation, "
        f"{core_minutes / args.workers:.1f} min on {args.workers} idle cores; {REPORT_GENERATIONS} "
        f"generations: {REPORT_GENERATIONS * core_minutes / args.workers / 60:.1f} h"
    )

    # Per core: CPU seconds of this one-threaded process, so that other work on the machine cancels out.
    seeds = scenario_seeds(args.seed, 1, args.runs)
    naive_steps = 0
    with single_threaded():
        error = naive_sensing_error(genomes[0], seeds[0], task, sim)
        start = time.process_time()
        for genome in genomes[: args.naive_genomes]:
            for seed in seeds:
                naive_steps += naive_run(genome, seed, task, sim)
        naive_cpu = time.process_time() - start
    naive_per_step = naive_cpu / naive_steps
    batched_per_step = serial_cpu / world_steps
    vs_naive = naive_per_step / batched_per_step
    print(
        f"naive (one world, one network, pymunk queries; readings within {error:.1e} of the kernel's): "
        f"{1e6 * naive_per_step:.0f} us CPU per world-step vs batched serial {1e6 * batched_per_step:.0f} "
        f"us: {vs_naive:.1f}x per core"
    )
    print(
        f"evaluator: speedup_{args.workers}_workers={speedup:.2f} physics_share={shares['physics']:.2f} "
        f"vs_naive={vs_naive:.1f} generation_minutes={generation_minutes:.1f}"
    )


if __name__ == "__main__":
    main()
