"""Throughput of the foraging world: the full lock-step batch against bare pymunk and a naive loop.

For 64 worlds of the exp2 mix (Khepera morphology) driven by random wheel commands, world-control-steps
per second of
  (a) full:  WorldBatch observe/act/step (sensing kernel, heuristic, drive law, bulk state, physics);
  (b) bare:  fresh copies of the same worlds replaying (a)'s control-body motion: per step only the bulk
      state read and velocity write that driving needs, and the pymunk steps (also shown: nothing
      driven, the robots standing);
  (c) naive: one world at a time, state read one attribute at a time, each sensor cone read by pymunk
      queries with the kernel's exact rule (``benchmarks/naive_sensing.py``: the same readings, so the
      same work), control velocities set one robot at a time (force drive: the wheels' full force and the
      damping impulse applied one robot at a time, without the torque ramp).
Rates are per second of this process's CPU time (``time.process_time``), so that other jobs on a shared
machine do not distort them; (a) and (b) alternate over rounds and the medians are compared. The last
line: ``sim: full_vs_bare=X full_vs_naive=Y generation_core_minutes=Z`` with Z the projected time of one
report-scale generation (500 episodes of 10,000 control steps) on one core, from (a).
Usage: python benchmarks/sim.py [--world report|original] [--worlds 64] [--steps 200] [--rounds 3]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from naive_sensing import isolate_robots, pymunk_observe

from neatm.sim import KHEPERA, SimConfig, WorldBatch, task_for
from neatm.sim.config import Drive
from neatm.sim.presets import WORLDS, world_config

EPISODES_PER_GENERATION = 500  # 100 genomes x 5 runs (tables 6 and 12)
STEPS_PER_EPISODE = 10_000  # table 12


def make_batch(n_worlds: int, sim: SimConfig) -> WorldBatch:
    return WorldBatch([KHEPERA] * n_worlds, list(range(n_worlds)), task_for("exp2"), sim)


def full(n_worlds: int, steps: int, sim: SimConfig, rng: np.random.Generator):
    """Rate, the WorldBatch's phase shares, and the control-body motion of every step."""
    batch = make_batch(n_worlds, sim)
    batch.observe()  # compiles the kernels (cached on disk after the first run)
    batch.act(rng.uniform(-1, 1, (n_worlds, batch.n_robots, 2)))
    batch.step()
    batch = make_batch(n_worlds, sim)
    motion = []
    start = time.process_time()
    for _ in range(steps):
        batch.observe()
        batch.act(rng.uniform(-1, 1, (n_worlds, batch.n_robots, 2)))
        batch.step()
        motion.append(tuple(a.copy() for a in batch.drive_output))
    seconds = time.process_time() - start
    total = sum(batch.timings.values())
    phases = {k: v / total for k, v in batch.timings.items()}  # wall-clock shares of the step
    return n_worlds * steps / seconds, phases, motion


def bare(n_worlds: int, sim: SimConfig, motion) -> float:
    """Fresh copies of the same worlds replaying the full run's control-body motion: per step only the
    bulk velocity write (with the bulk read it needs) and the pymunk steps, all worlds in one native call
    as the batch makes it; no sensing, no drive law, no heuristic, no bookkeeping. With ``motion`` None
    nothing is driven and the robots stand."""
    batch = make_batch(n_worlds, sim)
    dt, substeps = 1.0 / sim.physics.physics_hz, sim.physics.substeps
    steps = len(motion) if motion else 100
    start = time.process_time()
    for k in range(steps):
        if motion:
            batch.advance_physics(*motion[k])
        else:
            for world in batch.worlds:
                world.step(substeps, dt)
    return n_worlds * steps / (time.process_time() - start)


def naive(n_worlds: int, steps: int, sim: SimConfig, rng: np.random.Generator) -> float:
    batch = make_batch(n_worlds, sim)
    for world in batch.worlds:
        isolate_robots(world)
    dt, substeps, period = 1.0 / sim.physics.physics_hz, sim.physics.substeps, 1.0 / sim.physics.control_hz
    start = time.process_time()
    for world in batch.worlds:
        space = world.space
        for _ in range(steps):
            poses = [(b.position.x, b.position.y, b.angle) for b in world.robots]  # one attribute at a time
            pymunk_observe(space, poses, KHEPERA, sim)
            commands = rng.uniform(-1, 1, (len(world.robots), 2))
            if sim.drive.model is Drive.force:
                half, full = sim.arena.axle_length / 2, sim.arena.drive_force / 2
                for body, (left, right) in zip(world.robots, commands, strict=True):
                    body.apply_force_at_local_point((left * full, 0.0), (0.0, half))
                    body.apply_force_at_local_point((right * full, 0.0), (0.0, -half))
                    forward = body.velocity.dot(body.rotation_vector) * body.mass
                    kick = -sim.drive.forward_damping * max(
                        -sim.drive.forward_damping_cap, min(forward, sim.drive.forward_damping_cap)
                    )
                    body.apply_impulse_at_local_point((kick, 0.0))
                    body.angular_velocity *= 1 - sim.drive.spin_cut
            # (no control bodies with the force drive)
            for body, control, (left, right) in zip(world.robots, world.controls, commands, strict=False):
                speed = sim.arena.max_speed * (left + right) / 2
                spin = sim.arena.max_speed * (right - left) / sim.arena.axle_length
                half = spin * period / 2
                chord = body.angle + half
                speed *= math.sin(half) / half if half else 1.0
                control.velocity = (speed * math.cos(chord), speed * math.sin(chord))
                control.angular_velocity = spin
            for _ in range(substeps):
                space.step(dt)
            for body in world.resources:  # collection bookkeeping, one resource at a time
                _ = body.position.y, body.angle
    return n_worlds * steps / (time.process_time() - start)


def main(argv: list[str] | None = None) -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--world", default="report", choices=WORLDS, help="conf/world preset")
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--steps", type=int, default=200, help="control steps per timed round")
    parser.add_argument("--rounds", type=int, default=3, help="alternating full/bare rounds (median)")
    args = parser.parse_args(argv)
    if min(args.worlds, args.steps, args.rounds) < 1:
        parser.error("--worlds, --steps and --rounds must be positive")
    sim = world_config(args.world)
    rng = np.random.default_rng(0)
    full_rates, bare_rates, standing_rates, phases = [], [], [], []
    for _ in range(args.rounds):
        rate, phase, motion = full(args.worlds, args.steps, sim, rng)
        full_rates.append(rate)
        phases.append(phase)
        bare_rates.append(bare(args.worlds, sim, motion))
        standing_rates.append(bare(args.worlds, sim, None))
    naive_rate = naive(args.worlds, max(5, args.steps // 5), sim, rng)
    f, b = statistics.median(full_rates), statistics.median(bare_rates)
    phase = {k: statistics.median(p[k] for p in phases) for k in phases[0]}
    print(
        f"world={args.world} worlds={args.worlds} steps={args.steps} rounds={args.rounds} "
        "(exp2, khepera, random commands)"
    )
    print(f"(a) full : {f:9.0f} world-steps/s  ({1e6 / f:.0f} us per world-step)")
    print("          WorldBatch.timings shares: " + ", ".join(f"{k} {v:.0%}" for k, v in phase.items()))
    print(f"(b) bare : {b:9.0f} world-steps/s  ({1e6 / b:.0f} us per world-step)")
    standing = statistics.median(standing_rates)
    print(f"    bare, robots standing: {standing:.0f} world-steps/s (full_vs_standing={f / standing:.3f})")
    print(f"(c) naive: {naive_rate:9.0f} world-steps/s  ({1e6 / naive_rate:.0f} us per world-step)")
    minutes = EPISODES_PER_GENERATION * STEPS_PER_EPISODE / f / 60
    ratios = f"full_vs_bare={f / b:.3f} full_vs_naive={f / naive_rate:.1f}"
    print(f"sim: {ratios} generation_core_minutes={minutes:.1f}")


if __name__ == "__main__":
    main()
