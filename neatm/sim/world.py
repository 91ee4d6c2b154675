"""A lock-step batch of foraging worlds: observe, act, step, results.

Every world has its own morphology and seed; all share one task and one physics configuration. The
sensors, the pickup field and the drive law (with the guidance heuristic) run in compiled kernels over
all robots of all worlds at once, the bookkeeping in numpy; Python loops only over worlds (one pymunk
space each, its state read and written in bulk) and over rare events (a pickup, a collection).
Finished worlds drop out of the work.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .config import SimConfig, TaskConfig
from .drive import drive_law
from .episode import EpisodeResult
from .morphology import Morphology
from .physics import STATE_COLUMNS, World, place
from .sensors import CONE_COLUMNS, cone_table, pickups, sense, sense_options, sensor_model

#: The target area lies along the wall y = 0: the guidance heuristic steers attached robots this way.
TARGET_HEADING = -math.pi / 2
#: Resource status: never collected (yellow in figure 10), collected (cyan), collected then out (magenta).
UNCOLLECTED, COLLECTED, PUSHED_OUT = 0, 1, 2


@dataclass(frozen=True)
class Snapshot:
    """One world's state at one control step, for rendering."""

    step: int
    robots: np.ndarray  # (R, 3) x, y, heading
    resources: np.ndarray  # (M, 3) x, y, angle
    sides: np.ndarray  # (M,)
    status: np.ndarray  # (M,) UNCOLLECTED / COLLECTED / PUSHED_OUT
    attached: np.ndarray  # (R,) resource index or -1
    morphology: Morphology


def _seed_sequence(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        return np.random.SeedSequence(int(seed))
    raise ValueError(f"a world seed must be a non-negative int or a numpy SeedSequence, got {seed!r}")


class WorldBatch:
    """Many foraging worlds advanced together.

    ``observe()`` -> float32 (W, R, max_inputs); ``act(commands)`` with (W, R, 2) wheel commands in
    [-1, 1] (left, right); ``step()`` one control step (the pickup heuristic drives attached robots);
    ``done`` (W,); ``results()`` one EpisodeResult per world. ``timings`` accumulates seconds per phase
    (``physics``: pymunk stepping only; ``sensing``: ``observe``; ``control``: the rest of ``step``,
    i.e. drive law and heuristic, bulk state transfer, bookkeeping, pickups).
    """

    def __init__(
        self,
        morphologies: Sequence[Morphology],
        seeds: Sequence,
        task: TaskConfig,
        sim: SimConfig | None = None,
        starts: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
    ):
        """``starts``: optional start poses per world, (resources (M, 3), robots (R, 3)) rows of
        (x, y, angle), instead of drawing them from the seed (scripted scenes, calibration tests)."""
        sim = sim if sim is not None else SimConfig()
        morphologies = list(morphologies)
        seeds = list(seeds)
        if not morphologies:
            raise ValueError("WorldBatch needs at least one world")
        if len(morphologies) != len(seeds):
            raise ValueError(
                f"{len(morphologies)} morphologies but {len(seeds)} seeds: give one of each per world"
            )
        for m in morphologies:
            if not isinstance(m, Morphology):
                raise ValueError(f"morphologies must be Morphology objects, got {type(m).__name__}")
        if not isinstance(task, TaskConfig) or not isinstance(sim, SimConfig):
            raise ValueError("task must be a TaskConfig and sim a SimConfig")
        sequences = [_seed_sequence(s) for s in seeds]
        if starts is not None:
            starts = [(np.asarray(a, dtype=float), np.asarray(b, dtype=float)) for a, b in starts]
            want = ((task.n_resources, 3), (task.n_robots, 3))
            if len(starts) != len(seeds) or any((a.shape, b.shape) != want for a, b in starts):
                raise ValueError(f"starts must give, per world, poses of shapes {want}")

        self.sim, self.task, self.morphologies = sim, task, morphologies
        n_worlds, n_robots, n_res = len(morphologies), task.n_robots, task.n_resources
        self.n_worlds, self.n_robots, self.n_resources = n_worlds, n_robots, n_res
        self.max_inputs = max(m.n_inputs for m in morphologies)

        sizes = np.array(task.resource_sizes())
        self.sides = np.array(sim.resource_sides())[sizes]
        self.values = np.array(task.values())[sizes]
        self.value_total = float(self.values.sum())
        self._half_sides = self.sides / 2

        self.worlds = []
        for w, ss in enumerate(sequences):
            resources, robots = (
                starts[w] if starts is not None else place(np.random.default_rng(ss), sim, task)
            )
            self.worlds.append(World(sim, task, resources, robots))

        # Per-world cone tables, padded to the widest morphology.
        self._cones = np.zeros((n_worlds, max(1, max(len(m.sensors) for m in morphologies)), CONE_COLUMNS))
        self._n_sensors = np.array([len(m.sensors) for m in morphologies], dtype=np.int64)
        for w, m in enumerate(morphologies):
            if m.sensors:
                self._cones[w, : len(m.sensors)] = cone_table([sensor_model(s, sim) for s in m.sensors])

        self._sense_options = sense_options(sim)
        self._state = np.zeros((n_worlds, n_robots + n_res, 6))  # x, y, angle, vx, vy, spin
        self._raw = np.zeros_like(self._state)  # the same in pymunk's record order
        for w, world in enumerate(self.worlds):
            world.read(self._raw[w])
        np.take(self._raw, STATE_COLUMNS, axis=2, out=self._state)
        self._obs = np.zeros((n_worlds, n_robots, self.max_inputs), dtype=np.float32)
        self._commands = np.zeros((n_worlds, n_robots, 2))
        self._velocity = np.zeros((n_worlds, n_robots, 2))
        self._spin = np.zeros((n_worlds, n_robots))
        self._pickup = np.full((n_worlds, n_robots), -1, dtype=np.int64)

        self.attached = np.full((n_worlds, n_robots), -1, dtype=np.int64)
        self.status = np.full((n_worlds, n_res), UNCOLLECTED, dtype=np.int8)
        self.collected_by = np.zeros((n_worlds, n_res), dtype=np.int64)
        self.steps = np.zeros(n_worlds, dtype=np.int64)
        self._done = np.zeros(n_worlds, dtype=bool)
        self.failures: list[str | None] = [None] * n_worlds
        self.timings = {"physics": 0.0, "sensing": 0.0, "control": 0.0}
        self._control_dt = 1.0 / sim.control_hz
        self._physics_dt = 1.0 / sim.physics_hz

    # ----------------------------------------------------------------- views of the state
    @property
    def robots(self) -> np.ndarray:
        """(W, R, 6) x, y, heading, vx, vy, spin (a view: do not write)."""
        return self._state[:, : self.n_robots]

    @property
    def resources(self) -> np.ndarray:
        """(W, M, 6) x, y, angle, vx, vy, spin (a view: do not write)."""
        return self._state[:, self.n_robots :]

    @property
    def done(self) -> np.ndarray:
        return self._done.copy()

    # ----------------------------------------------------------------- the control loop
    def observe(self) -> np.ndarray:
        """Sensor readings of every robot: float32 (W, R, max_inputs); a finished world's rows are stale."""
        t = time.perf_counter()
        resources = self.resources
        sense(
            self.robots, resources, self._half_sides, self._cones, self._n_sensors, *self._sense_options,
            ~self._done, self._obs,
        )  # fmt: skip
        self.timings["sensing"] += time.perf_counter() - t
        return self._obs.copy()

    def act(self, commands: np.ndarray) -> None:
        """Wheel commands (W, R, 2), (left, right) in [-1, 1], for every robot the heuristic leaves free."""
        commands = np.asarray(commands, dtype=np.float64)
        if commands.shape != self._commands.shape:
            raise ValueError(f"commands must have shape {self._commands.shape}, got {commands.shape}")
        if not np.all(np.abs(commands) <= 1.0):  # also refuses NaN
            raise ValueError("wheel commands must be finite and within [-1, 1]")
        self._commands[:] = commands

    def step(self) -> None:
        """Advance every unfinished world by one control step."""
        t0 = time.perf_counter()
        live = np.flatnonzero(~self._done)
        if len(live) == 0:
            return
        sim, velocity, spin = self.sim, self._velocity, self._spin
        drive_law(
            self.robots, self._commands, self.attached, self._done, sim.max_speed, sim.axle_length,
            self._control_dt, sim.guidance_gain, TARGET_HEADING, velocity, spin,
        )  # fmt: skip
        substeps, dt, clock = sim.substeps, self._physics_dt, time.perf_counter
        physics = 0.0
        for w in live:
            world = self.worlds[w]
            world.drive(velocity[w], spin[w])
            t1 = clock()
            world.step(substeps, dt)
            physics += clock() - t1
            world.read(self._raw[w])
        self._state[live] = self._raw[live][..., STATE_COLUMNS]
        self.steps[live] += 1
        self._check_finite(live)
        self._bookkeep()
        self._pick_up()
        self._done |= (self.steps >= self.task.max_steps) | np.all(self.status == COLLECTED, axis=1)
        self.timings["physics"] += physics
        self.timings["control"] += time.perf_counter() - t0 - physics

    def results(self) -> list[EpisodeResult]:
        """One EpisodeResult per world (when ``done`` is all true; earlier, the state so far)."""
        out = []
        for w in range(self.n_worlds):
            collected = self.status[w] == COLLECTED
            value = float(self.values[collected].sum())
            by = self.collected_by[w][collected]
            failure = self.failures[w]
            # A failed world earns no time bonus: it did not finish, it broke.
            steps = self.task.max_steps if failure else int(self.steps[w])
            out.append(
                EpisodeResult(
                    fitness=self.task.fitness(value, self.value_total, steps),
                    value_collected=value,
                    value_total=self.value_total,
                    steps=int(self.steps[w]),
                    collected_by=tuple(int(b) for b in by),
                    value_cooperative=float(self.values[collected][by >= 2].sum()),
                    failure=failure,
                )
            )
        return out

    def snapshot(self, w: int) -> Snapshot:
        n = self.n_robots
        return Snapshot(
            step=int(self.steps[w]),
            robots=self._state[w, :n, :3].copy(),
            resources=self._state[w, n:, :3].copy(),
            sides=self.sides.copy(),
            status=self.status[w].copy(),
            attached=self.attached[w].copy(),
            morphology=self.morphologies[w],
        )

    # ----------------------------------------------------------------- pieces of a step
    def _check_finite(self, live: np.ndarray) -> None:
        bad = live[~np.isfinite(self._state[live]).all(axis=(1, 2))]
        for w in bad:
            self.failures[w] = f"non-finite physics state at control step {int(self.steps[w])}"
            self._done[w] = True
            self._state[w] = np.nan_to_num(self._state[w], nan=0.0, posinf=0.0, neginf=0.0)

    def _bookkeep(self) -> None:
        """Collected when wholly inside the target area, uncollected once any part leaves (4.1.1)."""
        res = self.resources
        reach = self._half_sides * (np.abs(np.cos(res[..., 2])) + np.abs(np.sin(res[..., 2])))
        # The wall bounds the target area's other sides; only its inner edge can be crossed.
        inside = res[..., 1] + reach <= self.sim.target_depth
        live = ~self._done[:, None]
        left = live & (self.status == COLLECTED) & ~inside
        self.status[left] = PUSHED_OUT
        arrived = live & (self.status != COLLECTED) & inside
        if not arrived.any():
            return
        for w, m in zip(*np.nonzero(arrived), strict=True):
            holders = np.flatnonzero(self.attached[w] == m)
            self.collected_by[w, m] = len(holders)
            for r in holders:
                self.worlds[w].release(int(r), int(m))
            self.attached[w, holders] = -1
        self.status[arrived] = COLLECTED

    def _pick_up(self) -> None:
        if not self.sim.guidance:
            return
        pickups(
            self.robots, self.resources, self._half_sides, self.attached, self.status != COLLECTED,
            ~self._done, self.sim.robot_radius, self.sim.pickup_depth, self.sim.pickup_width,
            self.sim.pickup_alignment, self._pickup,
        )  # fmt: skip
        for w, r in zip(*np.nonzero(self._pickup >= 0), strict=True):
            m = int(self._pickup[w, r])
            self.worlds[w].attach(int(r), m)
            self.attached[w, r] = m
