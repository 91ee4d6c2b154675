"""Cost of a generation by the size of the evaluator's units (``EvaluatorConfig.chunk_worlds``), side by side.

The same genomes (evolved size, random morphologies of 7-11 sensors: an evolved NEAT-M population, the
evaluator benchmark's ``population``) scored by the serial evaluator, cut into units of each size in
``--worlds-per-unit`` (worlds a unit holds: 5 genomes x 5 runs = 25 was the cut before chunk_worlds, 5
its default), per world preset, in alternating rounds; each size keeps its fastest round's CPU time (the
machine may be shared). Every episode must be identical whatever the cut, and is checked. The figures are
CPU microseconds of this process per world-step (the steps the episodes took), set-up included, and
each size's ratio to the first.

Why it matters: worlds in a unit step in lock-step, each control step visiting every world's pymunk space
in turn; past a few worlds they no longer stay in the core's cache between their steps.

Last line: ``unit_size: <world>_<n>_vs_<first>=R ...`` for each world and size after the first.

    python benchmarks/unit_size.py [--worlds report,original] [--worlds-per-unit 25,5,10]
        [--genomes 10] [--steps 10000] [--rounds 2]
"""

from __future__ import annotations

import argparse

import numpy as np
from evaluator import population, preset, timed_generation  # the sibling benchmark's

from neatm.evaluate import EvaluatorConfig
from neatm.sim import task_for

REPORT_STEPS = 10_000  # table 12


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", default="report,original", help="comma-separated world presets")
    parser.add_argument(
        "--worlds-per-unit", default="25,5,10", help="unit sizes in worlds; the first is the base"
    )
    parser.add_argument("--experiment", default="exp2")
    parser.add_argument("--genomes", type=int, default=10)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--steps", type=int, default=REPORT_STEPS)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sizes = [int(n) for n in args.worlds_per_unit.split(",")]
    for name, value in (("genomes", args.genomes), ("runs", args.runs), ("steps", args.steps),
                        ("rounds", args.rounds), ("worlds-per-unit", min(sizes))):  # fmt: skip
        if value < 1:
            raise SystemExit(f"--{name} must be at least 1")
    task = task_for(args.experiment, max_steps=args.steps)
    genomes = population(args.genomes, args.seed)
    configs = {
        n: EvaluatorConfig(backend="serial", runs=args.runs, progress=False, chunk_worlds=n) for n in sizes
    }
    print(
        f"{args.experiment}: {args.genomes} genomes of evolved size x {args.runs} runs x {args.steps} steps, "
        f"serial, units of {', '.join(map(str, sizes))} worlds, best of {args.rounds} alternating rounds"
    )
    ratios = []
    for world in args.worlds.split(","):
        sim, source = preset(world)
        best: dict[int, float] = {}
        results = {}
        for _ in range(args.rounds):
            for n in sizes:
                results[n], _, cpu, _, _ = timed_generation(configs[n], genomes, task, sim, args.seed)
                best[n] = min(best.get(n, cpu), cpu)
        first = results[sizes[0]]
        if not all(
            np.array_equal(r.fitness, first.fitness) and r.episodes == first.episodes
            for r in results.values()
        ):
            raise SystemExit(f"world={world}: the episodes differ between unit sizes")
        world_steps = sum(e.steps for runs in first.episodes for e in runs)
        base = best[sizes[0]]
        print(f"world {world} ({source}): episodes identical across unit sizes")
        for n in sizes:
            genomes_per_unit = configs[n].unit_genomes(args.runs)
            print(
                f"  units of {n:3d} worlds ({genomes_per_unit} genomes): {1e6 * best[n] / world_steps:6.1f} "
                f"us CPU per world-step, {best[n] / base:.2f}x of {sizes[0]}"
            )
        ratios += [f"{world}_{n}_vs_{sizes[0]}={best[n] / base:.2f}" for n in sizes[1:]]
    print("unit_size: " + " ".join(ratios))


if __name__ == "__main__":
    main()
