"""Cost of a unit of work under ``evaluator.layouts=fixed`` in a world without noise of its own
(conf/world/report.yaml): every world run, as before, against one world per genome (``rollout.run_unit``,
``distinct_runs``), side by side in one process, alternating.

One unit of 5 genomes of evolved size (benchmarks/evaluator.py's) x 5 runs of experiment 2, ``--steps``
control steps; each round checks that both give the same episodes, bit for bit. Wall seconds per unit
(best of the rounds); only the ratio means much on a shared machine.

Last line: ``fixed_layouts: every_world=X one_per_genome=Y s/unit ratio=R``.
Usage: python benchmarks/fixed_layouts.py [--steps 1000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from evaluator import population  # the sibling benchmark's genomes of evolved size

from neatm.evaluate import EvaluatorConfig, GenomeDecoder
from neatm.evaluate.rollout import Unit, run_scenarios, run_unit
from neatm.neat import NEATConfig
from neatm.sim import Scenario, task_for
from neatm.sim.presets import world_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    decoder = GenomeDecoder.for_run(NEATConfig(), EvaluatorConfig())
    task = dataclasses.replace(task_for("exp2"), max_steps=args.steps)
    scenarios = [Scenario(seed, layout=99) for seed in (11, 12, 13, 14, 15)]
    unit = Unit(population(5, 3), scenarios, task, world_config("report"), decoder)
    run_unit(dataclasses.replace(unit, task=dataclasses.replace(task, max_steps=20)))  # compile the kernels
    every, once = [], []
    for _ in range(args.rounds):
        start = time.perf_counter()
        episodes = run_scenarios(unit, unit.scenarios).episodes  # a world for every run, as before
        every.append(time.perf_counter() - start)
        start = time.perf_counter()
        result = run_unit(unit)
        once.append(time.perf_counter() - start)
        if result.episodes != episodes:
            raise SystemExit("fixed_layouts: one world per genome gave other episodes than every world")
    print(
        f"fixed_layouts: every_world={min(every):.2f} one_per_genome={min(once):.2f} s/unit "
        f"ratio={min(every) / min(once):.2f}"
    )


if __name__ == "__main__":
    main()
