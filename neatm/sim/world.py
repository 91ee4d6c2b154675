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

from .config import Drive, SimConfig, Steering, TaskConfig
from .drive import QUADRANT, TURN_TO_TARGET, force_drive, ground_states, kinematic_drive, wheel_commands
from .episode import EpisodeResult
from .morphology import Morphology
from .native import NativeWorlds
from .physics import World, place
from .pickup import SIDE_ANGLES, anchor, pickups
from .sensors import CONE_COLUMNS, cone_table, sense, sense_options, sensor_model

#: The target area lies along the wall y = 0: the guidance heuristic steers attached robots this way.
TARGET_HEADING = -math.pi / 2
#: Resource status: never collected (yellow in figure 10), collected (cyan), collected then out (magenta).
UNCOLLECTED, COLLECTED, PUSHED_OUT = 0, 1, 2
#: Spawn key of a world's update-order stream (SimConfig.shuffled_order), beside its placement's.
_ORDER_STREAM = 7
#: Steps of update-order draws made at once per world.
_ORDER_BLOCK = 256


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
        self._order_rngs = [
            np.random.default_rng(
                np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, _ORDER_STREAM))
            )
            for ss in sequences
        ]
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
        self._physics = NativeWorlds(self.worlds)  # every world's bodies written, stepped and read in bulk
        self._physics.state(np.arange(n_worlds), self._state)
        self._contacts = self._state[..., :3].copy()  # the poses before the last step (stale_contacts)
        self._obs = np.zeros((n_worlds, n_robots, self.max_inputs), dtype=np.float32)
        self._commands = np.zeros((n_worlds, n_robots, 2))
        self._wheels = np.zeros((n_worlds, n_robots, 2))
        self._velocity = np.zeros((n_worlds, n_robots, 2))
        self._spin = np.zeros((n_worlds, n_robots))
        self._new_velocity = np.zeros_like(self._velocity)
        self._new_spin = np.zeros_like(self._spin)
        # Update order: how often each robot acts before the next physics step, and whether it acted
        # after the last one (SimConfig.shuffled_order).
        self._acts = np.ones((n_worlds, n_robots), dtype=np.int64)
        self._after = np.zeros((n_worlds, n_robots), dtype=np.int64)
        self._order_draws = np.zeros((n_worlds, _ORDER_BLOCK, n_robots) if sim.shuffled_order else (0, 0, 0))
        self._pickup = np.full((n_worlds, n_robots, 3), -1, dtype=np.int64)
        # Ground friction that switches between static and kinetic limits (the original's joint).
        limits = self._friction_limits = self.worlds[0].friction_limits
        self._switching = bool(np.any(limits[:, 0] != limits[:, 1]))
        self._kinetic = np.zeros((n_worlds, len(limits)), dtype=bool)
        self._changed = np.zeros_like(self._kinetic)
        self._ground_velocity = np.zeros((n_worlds, len(limits), 3))
        # Attachment bookkeeping: the cap, the sticky side and its taken slots.
        self._slots = np.array(sim.slots())[sizes].astype(np.int64)
        self.holders = np.zeros((n_worlds, n_res), dtype=np.int64)
        self.sticky = np.full((n_worlds, n_res), -1, dtype=np.int64)
        self._taken = np.zeros((n_worlds, n_res, max(1, max(sim.slots()))), dtype=bool)

        self.attached = np.full((n_worlds, n_robots), -1, dtype=np.int64)
        self.status = np.full((n_worlds, n_res), UNCOLLECTED, dtype=np.int8)
        self.collected_by = np.zeros((n_worlds, n_res), dtype=np.int64)
        self.steps = np.zeros(n_worlds, dtype=np.int64)
        self._done = np.zeros(n_worlds, dtype=bool)
        self.failures: list[str | None] = [None] * n_worlds
        self.timings = {"physics": 0.0, "sensing": 0.0, "control": 0.0}
        self._control_dt = 1.0 / sim.control_hz
        self._physics_dt = 1.0 / sim.physics_hz
        self._decay = self.worlds[0].space.damping ** self._physics_dt  # damping of one physics step
        # What the native step writes: the drive into the robots' rows (force) or the control bodies'
        # (kinematic; they follow the robots and resources), every body's spin capped (JBox2D's cap).
        self._driven_row = 0 if sim.drive is Drive.force else n_robots + n_res
        self._spin_cap = math.inf if sim.max_rotation is None else sim.max_rotation * sim.physics_hz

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
        robots, resources = self.robots, self.resources
        if self.sim.stale_contacts:  # what is in a field is decided at the poses before the last step
            contacts = (self._contacts[:, : self.n_robots], self._contacts[:, self.n_robots :])
        else:
            contacts = (robots, resources)
        sense(
            robots, resources, *contacts, self._half_sides, self._cones, self._n_sensors,
            *self._sense_options, ~self._done, self._obs,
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
        self._drive(live)
        if self._switching:
            self._switch_friction(live)
        sim = self.sim
        physics = self._physics.advance(
            live, self._velocity, self._spin, self._driven_row, sim.drive is Drive.force, self._spin_cap,
            sim.substeps, self._physics_dt,
        )  # fmt: skip
        if sim.stale_contacts:
            self._contacts[live] = self._state[live, :, :3]
        self._physics.state(live, self._state)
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
    def _drive(self, live: np.ndarray) -> None:
        """The driven bodies' velocities for the next physics step, from the commands, the heuristic and
        (shuffled order) how often each robot acts before it."""
        sim, done = self.sim, self._done
        steering = QUADRANT if sim.steering is Steering.quadrant else TURN_TO_TARGET
        wheel_commands(
            self.robots, self._commands, self.attached, done, steering, sim.guidance_gain, TARGET_HEADING,
            self._wheels,
        )  # fmt: skip
        if sim.shuffled_order:
            # Every live world has taken as many steps; each world's stream is drawn a block at a time
            # (the same numbers as one draw per step), so the step itself is one array operation.
            k = int(self.steps[live[0]]) % _ORDER_BLOCK
            if k == 0:
                for w in live:
                    self._order_draws[w] = self._order_rngs[w].random((_ORDER_BLOCK, self.n_robots))
            before = self._order_draws[live, k] < 0.5
            self._acts[live] = self._after[live] + before
            self._after[live] = ~before
        velocity, spin = self._new_velocity, self._new_spin
        if sim.drive is Drive.kinematic:
            kinematic_drive(
                self.robots,
                self._wheels,
                done,
                sim.max_speed,
                sim.axle_length,
                self._control_dt,
                velocity,
                spin,
            )
            # A robot that did not act keeps its control body's motion.
            acted = self._acts > 0
            np.copyto(self._velocity, velocity, where=acted[..., None])
            np.copyto(self._spin, spin, where=acted)
            return
        force_drive(
            self.robots, self._wheels, self._acts, done, sim.robot_mass, sim.robot_inertia,
            sim.drive_force / 2, sim.axle_length / 2, sim.ramp_start, sim.max_speed, sim.ramp_world_x,
            sim.forward_damping, sim.forward_damping_cap, sim.spin_cut, self._control_dt, velocity, spin,
        )  # fmt: skip
        # pymunk moves a body with the velocity it has before the step, then adds force / m x dt and
        # damps, then solves: so the change goes in as the force that makes it, as JBox2D adds it after
        # its own position update (exact with one physics step per control step, the original's).
        scale = self._decay / self._physics_dt
        np.multiply(velocity, sim.robot_mass * scale, out=self._velocity)
        np.multiply(spin, sim.robot_inertia * scale, out=self._spin)

    def _switch_friction(self, live: np.ndarray) -> None:
        """Static or kinetic ground friction for the next step, from each body's velocity as it starts."""
        g = self._ground_velocity
        n = 0
        if self.sim.drive is Drive.force:  # the robots come first, with the drive's velocity
            n = self.n_robots
            g[:, :n, :2], g[:, :n, 2] = self._velocity, self._spin
        g[:, n:] = self.resources[..., 3:6]
        ground_states(
            g, self._decay, self.sim.static_speed, self.sim.static_spin, self._done, self._kinetic,
            self._changed,
        )
        self._physics.set_friction(self._changed, self._kinetic, self._friction_limits)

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
        self.holders[arrived] = 0
        self.sticky[arrived] = -1
        self._taken[arrived] = False

    def _pick_up(self) -> None:
        sim = self.sim
        if not sim.guidance:
            return
        offset = sim.robot_radius + sim.pickup_depth / 2 if sim.pickup_in_front else 0.0
        pickups(
            self.robots, self.resources, self._half_sides, self._slots, self.attached,
            self.status != COLLECTED, ~self._done, self.holders, self.sticky, self._taken, sim.robot_radius,
            sim.pickup_depth, sim.pickup_width, offset, sim.pickup_skin, sim.pickup_alignment,
            sim.sticky_side, sim.anchor_reach, self._pickup,
        )  # fmt: skip
        moved = set()
        for w, r in zip(*np.nonzero(self._pickup[..., 0] >= 0), strict=True):
            self._join(int(w), int(r), *(int(v) for v in self._pickup[w, r]))
            moved.add(int(w))
        for w in moved:
            self._reread(w)

    def attach(self, w: int, robot: int, resource: int, side: int, slot: int = -1) -> None:
        """Join a robot to a resource as a pickup does, at ``slot`` (-1: the middle) of ``side``
        (neatm.sim.pickup.LEFT ... BOTTOM), whatever the pickup field sees (scripted scenes)."""
        if self.attached[w, robot] >= 0:
            raise ValueError(f"robot {robot} of world {w} already holds resource {self.attached[w, robot]}")
        if self.sim.sticky_side:
            if not 0 <= slot < self._slots[resource] or self._taken[w, resource, slot]:
                raise ValueError(f"slot {slot} of resource {resource} is not free")
            self.sticky[w, resource] = side
            self._taken[w, resource, slot] = True
        self.holders[w, resource] += 1
        self._join(w, robot, resource, side, slot)
        self._reread(w)

    def _join(self, w: int, robot: int, resource: int, side: int, slot: int) -> None:
        point = anchor(side, slot, int(self._slots[resource]), float(self._half_sides[resource]))
        self.worlds[w].attach(robot, resource, point, float(SIDE_ANGLES[side]))
        self.attached[w, robot] = resource

    def _reread(self, w: int) -> None:
        """A weld snaps the robot square: observe() must see where it is now."""
        self._physics.read(np.array([w]))
        self._physics.state(np.array([w]), self._state)
