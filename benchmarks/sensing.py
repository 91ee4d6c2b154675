"""Cost of sensing under each world's sensor switches: today's defaults, conf/world/report.yaml and
conf/world/original.yaml (facts sheet section (c)), side by side in one process.

64 worlds of the exp2 mix with the Khepera morphology, at their start layouts and then after ``--steps``
control steps of seeded random commands (robots spread out, some against walls and each other);
microseconds of this process's CPU time per world per ``observe()`` (median of alternating rounds). Only
the ratios mean much on a shared machine.

``--against REV`` also times the sensor kernel of another revision (``neatm/sim/sensors.py`` as git has it
at REV, e.g. ``main`` or a commit) on the same worlds in the same rounds, alternating with this one, and
checks that both read the same bits; it prints REV's figures and this one's as a ratio per world. REV's
kernel must take this one's records (``sense(SenseSettings, SenseArrays)``, issue 20 on).

Last line: ``sensing: today=X report=Y original=Z us/world original/today=R`` (and, with ``--against``,
``this/REV: today=... report=... original=...``).
Usage: python benchmarks/sensing.py [--worlds 64] [--steps 100] [--calls 40] [--rounds 5] [--against REV]
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import neatm.sim.world as world_module
from neatm.sim import KHEPERA, SimConfig, WorldBatch, task_for
from neatm.sim.presets import world_config

ROOT = Path(__file__).resolve().parents[1]


def kernel_at(rev: str, folder: Path):
    """``sense`` of neatm/sim/sensors.py at git revision ``rev``, loaded as a module of neatm.sim (so that
    its relative imports are this checkout's) from a copy in ``folder``."""
    source = subprocess.run(
        ["git", "show", f"{rev}:neatm/sim/sensors.py"], cwd=ROOT, capture_output=True, text=True
    )
    if source.returncode != 0:
        raise SystemExit(f"--against: cannot read neatm/sim/sensors.py at {rev!r}: {source.stderr.strip()}")
    name = "sensors_at_" + "".join(c if c.isalnum() else "_" for c in rev)
    path = folder / f"{name}.py"
    path.write_text(source.stdout)
    spec = importlib.util.spec_from_file_location(f"neatm.sim.{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    if not hasattr(module, "SenseArrays"):
        raise SystemExit(f"--against: {rev!r} predates sense(SenseSettings, SenseArrays); name a later one")
    return module.sense


def time_observe(batch: WorldBatch, calls: int, kernel) -> tuple[float, np.ndarray]:
    """CPU microseconds per world per observe() with ``kernel`` as the sensor kernel, and the last reading."""
    world_module.sense = kernel
    start = time.process_time()
    for _ in range(calls):
        obs = batch.observe()
    return (time.process_time() - start) / calls / batch.n_worlds * 1e6, obs


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100, help="control steps before the second timing")
    parser.add_argument("--calls", type=int, default=40, help="observe() calls per timed round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--against", help="a git revision whose sensor kernel is timed alongside")
    args = parser.parse_args()
    for field in ("worlds", "calls", "rounds"):
        if getattr(args, field) < 1:
            raise SystemExit(f"--{field} must be at least 1")
    if args.steps < 0:
        raise SystemExit("--steps must be at least 0")
    sims = {"today": SimConfig(), "report": world_config("report"), "original": world_config("original")}
    task = task_for("exp2", max_steps=args.steps + 1)
    batches = {
        k: WorldBatch([KHEPERA] * args.worlds, list(range(args.worlds)), task, s) for k, s in sims.items()
    }
    this = world_module.sense
    with tempfile.TemporaryDirectory() as folder:
        kernels = {"this": this}
        if args.against:
            kernels[args.against] = kernel_at(args.against, Path(folder))
        rng = np.random.default_rng(0)
        medians: dict[tuple[str, str, str], float] = {}
        for layout in ("start", f"after {args.steps} steps"):
            if layout != "start":
                for batch in batches.values():
                    for _ in range(args.steps):
                        batch.act(rng.uniform(-1.0, 1.0, (batch.n_worlds, batch.n_robots, 2)))
                        batch.step()
            times: dict[tuple[str, str], list[float]] = {(w, k): [] for w in sims for k in kernels}
            for name, batch in batches.items():
                readings = {k: time_observe(batch, 1, kernel)[1] for k, kernel in kernels.items()}
                for k, obs in readings.items():  # compiled (or loaded from the cache) before timing
                    if not np.array_equal(obs.view(np.uint32), readings["this"].view(np.uint32)):
                        raise SystemExit(f"{k} and this checkout read different bits in world={name}")
            for _ in range(args.rounds):
                for name, batch in batches.items():
                    for k, kernel in kernels.items():
                        times[name, k].append(time_observe(batch, args.calls, kernel)[0])
            for (name, k), values in times.items():
                medians[layout, name, k] = statistics.median(values)
            line = " ".join(f"{name}={medians[layout, name, 'this']:.1f}" for name in sims)
            print(f"sensing at {layout}: {line} us/world")
            if args.against:
                old = " ".join(f"{name}={medians[layout, name, args.against]:.1f}" for name in sims)
                ratio = " ".join(
                    f"{name}={medians[layout, name, 'this'] / medians[layout, name, args.against]:.2f}"
                    for name in sims
                )  # fmt: skip
                print(f"  {args.against}: {old} us/world; this/{args.against}: {ratio}")
    world_module.sense = this
    med = {name: medians[layout, name, "this"] for name in sims}
    last = (
        "sensing: " + " ".join(f"{k}={v:.1f}" for k, v in med.items()) + " us/world "
        f"original/today={med['original'] / med['today']:.2f}"
    )
    if args.against:
        last += f" this/{args.against}: " + " ".join(
            f"{name}={med[name] / medians[layout, name, args.against]:.2f}" for name in sims
        )
    print(last)


if __name__ == "__main__":
    main()
