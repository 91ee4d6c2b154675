"""XOR with NEATConfig.stanley(): how often and how fast NEAT solves it.

Runs seeds 0..N-1 (default 20) for at most 100 generations each; a run is solved when a genome puts all
four outputs on the right side of 0.5. Evaluations count every genome evaluated up to and including the
solving generation (elites keep their scores, so they are not re-evaluated); the median is over all runs,
an unsolved run counting its whole budget. Stanley and Miikkulainen (2002): 4,755 evaluations on average,
no failure in 100 runs. Last line: ``xor: solved S/N, median evaluations E``.

    python benchmarks/xor.py [--seeds 20] [--generations 100] [--jobs 1] [--config stanley|report]
"""

from __future__ import annotations

import argparse
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

from neatm.neat import NEATConfig
from neatm.neat.xor import run_xor

CONFIGS = {"stanley": NEATConfig.stanley, "report": NEATConfig}


def one(seed: int, generations: int, config: str) -> tuple[int, bool, int, int, int, float]:
    t = time.perf_counter()
    run = run_xor(CONFIGS[config](), seed, generations)
    hidden = len(run.winner.hidden_nodes) if run.winner else -1
    return seed, run.solved, run.generations, run.evaluations, hidden, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--generations", type=int, default=100)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (the runs are independent)")
    ap.add_argument("--config", choices=sorted(CONFIGS), default="stanley", help="report: tables 6-8")
    args = ap.parse_args()
    if args.seeds < 1 or args.generations < 1 or args.jobs < 1:
        ap.error("--seeds, --generations and --jobs must be >= 1")
    seeds = range(args.seeds)
    if args.jobs == 1:
        results = [one(s, args.generations, args.config) for s in seeds]
    else:
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(one, seeds, [args.generations] * args.seeds, [args.config] * args.seeds))
    for seed, solved, gens, evals, hidden, secs in results:
        status = f"solved in generation {gens} ({hidden} hidden)" if solved else "not solved"
        print(f"seed {seed:2d}: {status}, {evals} evaluations, {secs:.1f} s")
    solved = sum(r[1] for r in results)
    median = statistics.median(r[3] for r in results)
    print(f"xor: solved {solved}/{args.seeds}, median evaluations {median:g}")


if __name__ == "__main__":
    main()
