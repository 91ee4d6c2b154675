"""One robot pushing a medium box (pickup off) in neatm, replaying the update orders the original ran with.

``pushmason.txt`` (``origharness.PushMason 1 100``) holds, per MASON seed, whether the pusher acted before
the physics in each of 30 steps and the box's velocity after each; neatm replays each order (as
tests/sim's PushTrace replay does) under the variants below and prints the mean speeds, how many seeds
agree to 0.01 m/s, the first step whose box velocity is 2 mm/s off (median), and neatm's speed over its
own update orders (seeds 0-99), for comparison with ``pushseeds.txt``. Usage:
``python benchmarks/original/replay_pushes.py [SEEDS]``.
"""

import math
import sys
from pathlib import Path

import numpy as np

from neatm.sim.calibration import drive, push, replay_order, scene
from neatm.sim.presets import world_config

JBOX2D = {"friction_before_solve": True, "kick_before_solve": True, "kick_keeps_positions": True,
          "bounce_before_friction": True, "friction_per_iteration": True}  # fmt: skip
CONTACTS = {**JBOX2D, "polygon_skin": 0.01, "collision_bias": 0.107, "friction_between_contacts": True}
POSITIONS = {**CONTACTS, "collision_bias": 1.0, "box2d_positions": True}
VARIANTS = {
    "contact switches": CONTACTS,
    "+ box2d_positions (bias 1.0)": POSITIONS,
    "+ rest_only_untouched": {**POSITIONS, "rest_only_untouched": True},
}


def main() -> None:
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rows = [line.split() for line in (Path(__file__).parent / "pushmason.txt").read_text().splitlines()]
    rows = [r for r in rows if not r[0].startswith("#")][:seeds]
    theirs = np.array([float(r[1]) for r in rows])
    print(f"the original (MASON seeds 1-{len(rows)}): {theirs.mean():.3f} m/s")
    for name, physics in VARIANTS.items():
        sim = world_config("original", pickup={"guidance": False}, physics=physics)
        mine, first = [], []
        for _, _, flags, *vy in rows:
            batch = scene([[10.0, 12.0 - 0.3 - 0.152, math.pi / 2]], [[10.0, 12.0, 0.0]], sizes=(1,), sim=sim)
            replay_order(batch, [c == "1" for c in flags])
            box = []
            for _ in range(30):
                drive(batch, (1.0, 1.0), 1)
                box.append(batch.resources[0, 0, 4])
            mine.append(float(np.hypot(*(batch.resources[0, 0, :2] - [10.0, 12.0]))) / 3.0)
            off = np.nonzero(np.abs(np.array(box) - np.array(vy, dtype=float)) > 0.002)[0]
            first.append(int(off[0]) if len(off) else 30)
        mine = np.array(mine)
        own = np.array([push(sim, 1, 1, seed=s) for s in range(len(rows))])
        close = int(np.sum(abs(mine - theirs) < 0.01))
        print(
            f"{name}: replayed {mine.mean():.3f} m/s, within 0.01 in {close} of "
            f"{len(rows)}, first step 2 mm/s off: median {int(np.median(first))}; neatm's own orders (seeds "
            f"0-{len(rows) - 1}): {own.mean():.3f} +- {own.std() / math.sqrt(len(own)):.3f}"
        )


if __name__ == "__main__":
    main()
