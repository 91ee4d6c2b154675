"""Cost of sensing under each world's sensor switches: today's defaults, conf/world/report.yaml and
conf/world/original.yaml (facts sheet section (c)), side by side in one process.

64 worlds of the exp2 mix with the Khepera morphology, at their start layouts; microseconds of this
process's CPU time per world per ``observe()`` (median of alternating rounds). Only the ratios mean much
on a shared machine. Last line: ``sensing: today=X report=Y original=Z us/world original/today=R``.
Usage: python benchmarks/sensing.py [--worlds 64] [--calls 40] [--rounds 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

from neatm.sim import KHEPERA, SimConfig, WorldBatch, task_for
from neatm.sim.presets import world_config


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--calls", type=int, default=40, help="observe() calls per timed round")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    sims = {"today": SimConfig(), "report": world_config("report"), "original": world_config("original")}
    task = task_for("exp2")
    batches = {
        k: WorldBatch([KHEPERA] * args.worlds, list(range(args.worlds)), task, s) for k, s in sims.items()
    }
    for batch in batches.values():
        batch.observe()  # compiled (or loaded from the cache) before timing
    times: dict[str, list[float]] = {k: [] for k in sims}
    for _ in range(args.rounds):
        for name, batch in batches.items():
            start = time.process_time()
            for _ in range(args.calls):
                batch.observe()
            times[name].append((time.process_time() - start) / args.calls / args.worlds * 1e6)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(
        "sensing: " + " ".join(f"{k}={v:.1f}" for k, v in med.items()) + " us/world "
        f"original/today={med['original'] / med['today']:.2f}"
    )


if __name__ == "__main__":
    main()
