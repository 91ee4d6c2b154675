"""world=original's CPU time per world-step with and without ``physics.box2d_positions``, in one process.

The preset, the contact switches with collision_bias 1.0, and the same with box2d_positions (and with
rest_only_untouched), stepped alternately in blocks (exp2 layouts, 8 worlds of 20 robots, forward-turning
wheel commands, sensing included), so that the machine's load changes hit all alike. Usage:
``python benchmarks/original/positions_cost.py [ROUNDS]``.
"""

import sys
import time

import numpy as np

from neatm.sim import KHEPERA_ORIGINAL, WorldBatch, task_for
from neatm.sim.presets import world_config

CONTACTS = {
    "friction_before_solve": True, "kick_before_solve": True, "kick_keeps_positions": True,
    "bounce_before_friction": True, "friction_per_iteration": True, "polygon_skin": 0.01,
    "friction_between_contacts": True, "collision_bias": 1.0,
}  # fmt: skip
CONFIGS = {
    "preset": {},
    "contact switches, bias 1.0": CONTACTS,
    "+ box2d_positions": {**CONTACTS, "box2d_positions": True},
    "+ rest_only_untouched": {**CONTACTS, "box2d_positions": True, "rest_only_untouched": True},
}
WORLDS, BLOCK = 8, 100


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    task = task_for("exp2")
    batches = {
        name: WorldBatch([KHEPERA_ORIGINAL] * WORLDS, list(range(WORLDS)), task,
                         world_config("original", physics=physics))
        for name, physics in CONFIGS.items()
    }  # fmt: skip
    rng = np.random.default_rng(0)
    commands = np.ones((BLOCK, WORLDS, task.n_robots, 2))
    commands[..., 1] = rng.uniform(0.0, 1.0, (BLOCK, WORLDS, task.n_robots))
    for batch in batches.values():  # compile and warm the caches
        for k in range(20):
            batch.observe()
            batch.act(commands[k])
            batch.step()
    times = {name: [] for name in batches}
    for _ in range(rounds):
        for name, batch in batches.items():
            start = time.process_time()
            for k in range(BLOCK):
                batch.observe()
                batch.act(commands[k])
                batch.step()
            times[name].append((time.process_time() - start) / (BLOCK * WORLDS) * 1e6)
    for name, v in times.items():
        blocks = f"median of {rounds} blocks of {BLOCK} steps x {WORLDS} worlds"
        print(f"{name}: {np.median(v):.1f} us CPU per world-step ({blocks}: {np.round(v, 1).tolist()})")
    base = np.array(times["contact switches, bias 1.0"])
    for name in ("+ box2d_positions", "+ rest_only_untouched"):
        ratio = np.array(times[name]) / base
        print(f"{name} / contact switches, bias 1.0, per round: {np.round(ratio, 3).tolist()}, "
              f"median {np.median(ratio):.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
