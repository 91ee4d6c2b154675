"""Time the evolutionary step (ask + tell) of a population of 100 with the report's NEATConfig.

The step must stay negligible next to evaluation. Fitness here is a seeded random draw, so the timing
covers breeding and speciation only; the reference activation of every genome on one input vector is
timed alongside as a yardstick (evaluation proper runs whole episodes, far longer still).

    python benchmarks/neat_step.py [--generations 200] [--inputs 8] [--outputs 2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from neatm.neat import NEATConfig, Population, activate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generations", type=int, default=200)
    ap.add_argument("--inputs", type=int, default=8, help="the Khepera morphology: bottom sensor + 7")
    ap.add_argument("--outputs", type=int, default=2)
    args = ap.parse_args()
    if args.generations < 2:
        ap.error("--generations must be >= 2")
    cfg = NEATConfig()
    pop = Population(cfg, args.inputs, args.outputs, seed=0)
    rng = np.random.default_rng(1)
    x = rng.random(args.inputs)
    ask_s, tell_s, act_s = [], [], []
    for _ in range(args.generations):
        t0 = time.perf_counter()
        genomes = pop.ask()
        t1 = time.perf_counter()
        for g in genomes:
            activate(g, x)
        t2 = time.perf_counter()
        pop.tell(rng.random(len(genomes)) * 100.0)
        t3 = time.perf_counter()
        ask_s.append(t1 - t0)
        act_s.append(t2 - t1)
        tell_s.append(t3 - t2)
    links = np.mean([len(g.links) for g in pop.genomes])
    hidden = np.mean([len(g.hidden_nodes) for g in pop.genomes])
    ask_ms, tell_ms, act_ms = (1e3 * float(np.median(v[1:])) for v in (ask_s, tell_s, act_s))
    print(
        f"population {cfg.population_size}, {args.generations} generations, "
        f"{len(pop.species)} species at the end"
    )
    print(f"genomes at the end: {links:.1f} links, {hidden:.2f} hidden nodes on average")
    print(
        f"median per generation: ask {ask_ms:.2f} ms, tell {tell_ms:.2f} ms, "
        f"ask+tell {ask_ms + tell_ms:.2f} ms"
    )
    print(f"yardstick: one reference activation of every asked genome {act_ms:.2f} ms")
    print(f"neat_step: ask+tell {ask_ms + tell_ms:.2f} ms per generation of {cfg.population_size}")


if __name__ == "__main__":
    main()
