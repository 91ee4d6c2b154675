"""A lock-step batch of foraging worlds: observe, act, step, results.

Every world has its own morphology and seed; all share one task and one physics configuration. A
control step is a few compiled calls over all robots of all worlds at once: the drive phase (guidance
heuristic, update order, drive law, ground-friction decision; ``drive.drive_step``), the physics with the
bulk state transfer (``native``), the bookkeeping (collected, pushed out, done; ``_tally`` here) and the
pickup test (``pickup.pickups``). Python handles only the rare events they report (a joint to make or to
remove, a world whose state is not finite). Finished worlds drop out of the work.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from .config import BottomResponse, Drive, FieldShape, Joint, Sensing, SimConfig, Steering, TaskConfig
from .drive import QUADRANT, TURN_TO_TARGET, DriveArrays, DriveSettings, drive_step
from .episode import EpisodeResult
from .morphology import Morphology
from .native import NativeWorlds
from .physics import World, place
from .pickup import PICK_RESOURCE, SIDE_ANGLES, PickupArrays, PickupSettings, anchor, pickups
from .positions import PositionArrays, position_arrays
from .sensors import CONE_COLUMNS, SenseArrays, SenseSettings, cone_table, sense, sensor_model
from .state import ANGLE, POSE_WIDTH, STATE_WIDTH, Y

#: The target area lies along the wall y = 0: the guidance heuristic steers attached robots this way.
TARGET_HEADING = -math.pi / 2
#: Resource status: never collected (yellow in figure 10), collected (cyan), collected then out (magenta).
UNCOLLECTED, COLLECTED, PUSHED_OUT = 0, 1, 2
#: Spawn key of a world's update-order stream (sim.drive.shuffled_order), beside its placement's.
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


def start_layout(seed, sim: SimConfig, task: TaskConfig) -> tuple[np.ndarray, np.ndarray]:
    """The start poses, (resources (M, 3), robots (R, 3)), that a world seeded with ``seed`` is given."""
    return place(np.random.default_rng(_seed_sequence(seed)), sim, task)


@dataclass(frozen=True)
class Scenario:
    """One episode's circumstances, all a world needs besides its robots, task and physics.

    ``seed`` seeds the world's own draws (MASON's update order) and, unless ``layout`` is given, its start
    layout; ``layout``: the seed of a start layout shared with other scenarios (``EvaluatorConfig.layouts``
    = ``fixed``). ``heldout``: one of a run's held-out layouts (``evaluate.seeding``), which no generation
    is scored on; it changes nothing in the world and names where the scenario comes from.
    """

    seed: int
    layout: int | None = None
    heldout: bool = False

    def __post_init__(self) -> None:
        for name in ("seed", "layout"):
            value = getattr(self, name)
            if value is not None:
                _seed_sequence(value)  # refuses what no world could be seeded with

    @property
    def placed_by(self) -> int:
        """The seed the start layout is drawn from."""
        return self.seed if self.layout is None else self.layout

    def describe(self) -> str:
        where = f"layout {self.layout}" if self.layout is not None else "its own layout"
        return f"{'held-out ' if self.heldout else ''}scenario seed {self.seed}, {where}"


def as_scenario(scenario) -> Scenario:
    """A Scenario, or a plain world seed as the Scenario it stands for."""
    return scenario if isinstance(scenario, Scenario) else Scenario(scenario)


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
        scenarios: Sequence,
        task: TaskConfig,
        sim: SimConfig | None = None,
        starts: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
    ):
        """One world per morphology and scenario (a ``Scenario``, or a plain seed for ``Scenario(seed)``):
        the only way into a world, for the evaluator, held-out scoring and every replay alike.

        ``starts``: optional start poses per world, (resources (M, 3), robots (R, 3)) rows of
        (x, y, angle), instead of the scenarios' layouts (scripted scenes, calibration tests)."""
        sim = sim if sim is not None else SimConfig()
        morphologies = list(morphologies)
        scenarios = [as_scenario(s) for s in scenarios]
        if not morphologies:
            raise ValueError("WorldBatch needs at least one world")
        if len(morphologies) != len(scenarios):
            raise ValueError(
                f"{len(morphologies)} morphologies but {len(scenarios)} scenarios: give one of each per world"
            )
        for m in morphologies:
            if not isinstance(m, Morphology):
                raise ValueError(f"morphologies must be Morphology objects, got {type(m).__name__}")
        if not isinstance(task, TaskConfig) or not isinstance(sim, SimConfig):
            raise ValueError("task must be a TaskConfig and sim a SimConfig")
        sequences = [_seed_sequence(s.seed) for s in scenarios]
        if starts is not None:
            starts = [(np.asarray(a, dtype=float), np.asarray(b, dtype=float)) for a, b in starts]
            want = ((task.n_resources, 3), (task.n_robots, 3))
            if len(starts) != len(scenarios) or any((a.shape, b.shape) != want for a, b in starts):
                raise ValueError(f"starts must give, per world, poses of shapes {want}")
        else:  # a layout shared by many scenarios is placed once
            layouts = {s.placed_by: None for s in scenarios}
            layouts = {seed: start_layout(seed, sim, task) for seed in layouts}
            starts = [layouts[s.placed_by] for s in scenarios]

        self.sim, self.task, self.morphologies, self.scenarios = sim, task, morphologies, scenarios
        n_worlds, n_robots, n_res = len(morphologies), task.n_robots, task.n_resources
        self.n_worlds, self.n_robots, self.n_resources = n_worlds, n_robots, n_res
        self.max_inputs = max(m.n_inputs for m in morphologies)

        sizes = np.array(task.resource_sizes())
        self.sides = np.array(sim.arena.resource_sides())[sizes]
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
        for resources, robots in starts:
            self.worlds.append(World(sim, task, resources, robots))

        # Per-world cone tables, padded to the widest morphology.
        self._cones = np.zeros((n_worlds, max(1, max(len(m.sensors) for m in morphologies)), CONE_COLUMNS))
        self._n_sensors = np.array([len(m.sensors) for m in morphologies], dtype=np.int64)
        for w, m in enumerate(morphologies):
            if m.sensors:
                self._cones[w, : len(m.sensors)] = cone_table([sensor_model(s, sim) for s in m.sensors])

        self._state = np.zeros((n_worlds, n_robots + n_res, STATE_WIDTH))  # sim.state's columns
        self._physics = NativeWorlds(self.worlds)  # every world's bodies written, stepped and read in bulk
        self._physics.state(np.arange(n_worlds), self._state)
        # the poses before the last step (stale_contacts)
        self._contacts = self._state[..., :POSE_WIDTH].copy()
        self._obs = np.zeros((n_worlds, n_robots, self.max_inputs), dtype=np.float32)
        self._commands = np.zeros((n_worlds, n_robots, 2))
        self._wheels = np.zeros((n_worlds, n_robots, 2))
        # The drive's output rows: robots, then (friction_before_solve) the resources' friction forces.
        driven = n_robots + n_res if sim.physics.friction_before_solve else n_robots
        self._velocity = np.zeros((n_worlds, driven, 2))
        self._spin = np.zeros((n_worlds, driven))
        self._also_force = np.zeros((n_worlds, driven, 3) if sim.physics.kick_before_solve else (0, 0, 3))
        split = sim.physics.bounce_before_friction
        self._friction_force = np.zeros((n_worlds, driven, 3) if split else (0, 0, 3))
        between = sim.physics.friction_between_contacts
        self._joint_limits = np.zeros((n_worlds, driven) if between else (0, 0))
        untouched = sim.physics.rest_only_untouched
        self._touching = np.zeros((n_worlds, driven) if untouched else (0, 0), dtype=bool)
        self._new_velocity = np.zeros((n_worlds, n_robots, 2))
        self._new_spin = np.zeros((n_worlds, n_robots))
        # Update order: how often each robot acts before the next physics step, and whether it acted
        # after the last one (sim.drive.shuffled_order).
        self._acts = np.ones((n_worlds, n_robots), dtype=np.int64)
        self._after = np.zeros((n_worlds, n_robots), dtype=np.int64)
        self._order_draws = np.zeros(
            (n_worlds, _ORDER_BLOCK, n_robots) if sim.drive.shuffled_order else (0, 0, 0)
        )
        self._picked = np.full((n_worlds, n_robots, 3), -1, dtype=np.int64)
        # Ground friction that switches between static and kinetic limits (the original's joint).
        limits = self.worlds[0].friction_limits
        switching = bool(np.any(limits[:, 0] != limits[:, 1])) and not sim.physics.friction_before_solve
        self._kinetic = np.zeros((n_worlds, len(limits)), dtype=bool)
        self._changed = np.zeros_like(self._kinetic)
        self._ground_velocity = np.zeros((n_worlds, len(limits), 3))
        # Attachment bookkeeping: the cap, the sticky side and its taken slots.
        self._slots = np.array(sim.pickup.slots())[sizes].astype(np.int64)
        self.holders = np.zeros((n_worlds, n_res), dtype=np.int64)
        self.sticky = np.full((n_worlds, n_res), -1, dtype=np.int64)
        self._taken = np.zeros((n_worlds, n_res, max(1, max(sim.pickup.slots()))), dtype=bool)

        self.attached = np.full((n_worlds, n_robots), -1, dtype=np.int64)
        # sim.pickup.weld_bounce: the welded pair's restitution (Box2D's max rule), and each welded robot's
        # separation from its face as the last step left it.
        welds = sim.pickup.weld_bounce and sim.pickup.joint is Joint.weld and sim.drive.model is Drive.force
        restitution = max(sim.physics.robot_restitution, sim.physics.resource_restitution)
        bounce_e = restitution if welds else 0.0
        self._bounce = np.zeros((n_worlds, n_robots))
        self.status = np.full((n_worlds, n_res), UNCOLLECTED, dtype=np.int8)
        self.collected_by = np.zeros((n_worlds, n_res), dtype=np.int64)
        self.steps = np.zeros(n_worlds, dtype=np.int64)
        self._done = np.zeros(n_worlds, dtype=bool)
        # What a step's bookkeeping leaves the pickup test, and the joints it releases (world, robot, res).
        self._active = np.zeros(n_worlds, dtype=bool)
        self._available = np.zeros((n_worlds, n_res), dtype=bool)
        self._releases = np.zeros((n_worlds * n_robots, 3), dtype=np.int64)
        self.failures: list[str | None] = [None] * n_worlds
        self.timings = {"physics": 0.0, "sensing": 0.0, "control": 0.0}
        control_dt = 1.0 / sim.physics.control_hz
        physics_dt = 1.0 / sim.physics.physics_hz
        decay = self.worlds[0].space.damping ** physics_dt  # damping of one physics step
        # What the native step writes: the drive into the robots' rows (force) or the control bodies'
        # (kinematic; they follow the robots and resources), every body's spin capped (JBox2D's cap).
        driven_row = 0 if sim.drive.model is Drive.force else n_robots + n_res
        spin_cap = (
            math.inf
            if sim.physics.max_rotation is None
            else sim.physics.max_rotation * sim.physics.physics_hz
        )
        # pymunk moves a body with the velocity it has before the step, then adds force / m x dt and
        # damps, then solves: so the force drive's change goes in as the force that makes it, as JBox2D
        # adds it after its own position update (exact with one physics step per control step, the
        # original's).
        scale = decay / physics_dt
        force_scale, torque_scale = sim.arena.robot_mass * scale, sim.arena.robot_inertia * scale
        self._robots, self._resources = self._state[:, :n_robots], self._state[:, n_robots:]
        # The live worlds, in order, in front (the bookkeeping rewrites them), and the steps they took.
        self._live = np.arange(n_worlds)
        self._n_live, self._live_view, self._live_steps = n_worlds, self._live, 0
        # Each kernel's arguments but the live worlds (and the update-order row), gathered once, since a
        # step's Python runs with cold caches: a settings record (numbers and flags from the configs) and
        # an arrays record (arrays written in place), NamedTuples that numba unpacks at compile time.
        kinematic = sim.drive.model is Drive.kinematic
        arena, physics, drive, pickup = sim.arena, sim.physics, sim.drive, sim.pickup
        turns = self._physics.rotations[:, :n_robots]
        squares = self._physics.rotations[:, n_robots : n_robots + n_res]
        self._drive = DriveSettings(
            steering=QUADRANT if pickup.steering is Steering.quadrant else TURN_TO_TARGET,
            gain=pickup.guidance_gain,
            target_heading=TARGET_HEADING,
            shuffled=drive.shuffled_order,
            kinematic=kinematic,
            max_speed=arena.max_speed,
            axle=arena.axle_length,
            period=control_dt,
            mass=arena.robot_mass,
            inertia=arena.robot_inertia,
            full=arena.drive_force / 2,
            half_axle=arena.axle_length / 2,
            ramp_start=drive.ramp_start,
            world_x=drive.ramp_world_x,
            damping=drive.forward_damping,
            cap=drive.forward_damping_cap,
            spin_cut=drive.spin_cut,
            force_scale=force_scale,
            torque_scale=torque_scale,
            switching=switching,
            decay=decay,
            static_speed=physics.static_speed,
            static_spin=physics.static_spin,
            bounce_e=bounce_e,
            before_solve=physics.friction_before_solve,
            scale=scale,
            as_velocity=physics.kick_before_solve,
            split_friction=physics.bounce_before_friction,
            passes=physics.solver_iterations if physics.friction_per_iteration else 0,
            between=physics.friction_between_contacts,
            untouched=physics.rest_only_untouched,
            pair_spin=physics.weld_spin_friction,
            spin_cap=spin_cap,
        )
        self._drive_arrays = DriveArrays(
            self._robots, turns, self._resources, self._commands, self.attached, self._done,
            self._order_draws, self._acts, self._after, self._wheels, self._new_velocity, self._new_spin,
            self._velocity, self._spin, self._ground_velocity, self._kinetic, self._changed,
            masses=np.array(arena.resource_masses())[sizes],
            holders=self.holders,
            bounce=self._bounce,
            limits=limits,
            ground_inertia=self.worlds[0].ground_inertia,
            also_force=self._also_force,
            friction=self._friction_force,
            joint_limits=self._joint_limits,
            touching=self._touching,
        )  # fmt: skip
        kick = physics.kick_before_solve
        self._advance = dict(
            driven=driven_row,
            force=not kinematic and not kick,
            spin_cap=spin_cap,
            substeps=physics.substeps,
            dt=physics_dt,
            # (never switching with kick_before_solve)
            changed=self._changed if switching else None,
            kinetic=self._kinetic if switching else None,
            also_force=self._also_force if kick else None,
            keep_positions=kick and physics.kick_keeps_positions,
            # sim.physics.friction_between_contacts: the ground joints' limits the drive kernel sets
            joint_limits=self._joint_limits if physics.friction_between_contacts else None,
        )  # native.advance's keywords
        if physics.box2d_positions:  # Box2D's position correction after each step
            self._advance["positions"] = self._positions(sim)
        self._kept_poses = self._contacts if sim.sensors.stale_contacts else None
        sensors = sim.sensors
        self._sense = SenseSettings(
            radius=arena.robot_radius,
            arena=arena.arena_size,
            target_depth=arena.target_depth,
            triangle=sensors.sensor_field is FieldShape.triangle,
            ray_resources=sensors.resource_sensing is Sensing.original,
            original_robots=sensors.robot_sensing is Sensing.original,
            original_walls=sensors.wall_sensing is Sensing.original,
            stale=sensors.stale_contacts,
            bottom_offset=sensors.bottom_offset,
            bottom_gamma=sensors.bottom_response is BottomResponse.gamma,
            bottom_radius=sensors.bottom_radius,
            bottom_height=sensors.bottom_height,
            jbox2d=sensors.jbox2d_rotation,
        )
        # what is in a field is decided at the poses before the last step (stale_contacts), else now
        contacts = self._contacts if sensors.stale_contacts else self._state
        self._sense_arrays = SenseArrays(
            self._robots, self._resources, contacts[:, :n_robots], contacts[:, n_robots:], self._half_sides,
            self._cones, self._n_sensors, self._done, self._obs,
        )  # fmt: skip
        self._tally = TallySettings(target_depth=arena.target_depth, max_steps=task.max_steps)
        self._tally_arrays = TallyArrays(
            self._physics.non_finite, self._resources, self._half_sides, self.attached, self.status,
            self.collected_by, self.holders, self.sticky, self._taken, self.steps, self._done, self._active,
            self._available, self._releases, self._live,
        )  # fmt: skip
        self._pickup = PickupSettings(
            depth=pickup.pickup_depth,
            width=pickup.pickup_width,
            # the field's centre: ahead of the robot's rim, or on its centre
            offset=arena.robot_radius + pickup.pickup_depth / 2 if pickup.pickup_in_front else 0.0,
            skin=pickup.pickup_skin,
            alignment=pickup.pickup_alignment,
            use_sticky=pickup.sticky_side,
            reach=pickup.anchor_reach,
        )
        self._pickup_arrays = PickupArrays(
            self._robots, self._resources, turns, squares, self._half_sides, self._slots, self.attached,
            self._available, self._active, self.holders, self.sticky, self._taken, self._picked,
        )  # fmt: skip

    # ----------------------------------------------------------------- views of the state
    @property
    def robots(self) -> np.ndarray:
        """(W, R, 6) x, y, heading, vx, vy, spin (a view: do not write)."""
        return self._robots

    @property
    def resources(self) -> np.ndarray:
        """(W, M, 6) x, y, angle, vx, vy, spin (a view: do not write)."""
        return self._resources

    @property
    def done(self) -> np.ndarray:
        return self._done.copy()

    @property
    def native(self) -> NativeWorlds:
        """The worlds' pymunk spaces in bulk: every body's record after the last step (benchmarks)."""
        return self._physics

    @property
    def drive_output(self) -> tuple[np.ndarray, np.ndarray]:
        """What the last step's drive gave the physics: velocity (W, rows, 2) and spin (W, rows), the
        control bodies' velocities (kinematic drive) or the robots' forces and torques (force drive)
        (views: do not write)."""
        return self._velocity, self._spin

    def _positions(self, sim: SimConfig) -> PositionArrays:
        """The geometry and masses of sim.physics.box2d_positions' correction (``native.advance``)."""
        world = self.worlds[0]
        bodies = world.robots + world.resources
        return position_arrays(
            self.n_robots, sim.arena.robot_radius, self._half_sides, sim.physics.polygon_skin,
            sim.arena.arena_size, [b.mass for b in bodies], [b.moment for b in bodies], self._touching,
        )  # fmt: skip

    def advance_physics(self, velocity: np.ndarray, spin: np.ndarray) -> float:
        """The physics part of a step alone, for every world: ``velocity`` and ``spin`` (as ``drive_output``
        gives them) written into the bodies, the physics steps taken, the bodies read back; no sensing,
        drive law or bookkeeping (benchmarks/sim.py's bare rate). Returns the seconds of physics steps."""
        self._velocity[:], self._spin[:] = velocity, spin
        return self._physics.advance(np.arange(self.n_worlds), self._velocity, self._spin, **self._advance)

    # ----------------------------------------------------------------- the control loop
    def observe(self) -> np.ndarray:
        """Sensor readings of every robot: float32 (W, R, max_inputs); a finished world's rows are stale."""
        t = time.perf_counter()
        sense(self._sense, self._sense_arrays)
        self.timings["sensing"] += time.perf_counter() - t
        return self._obs.copy()

    def act(self, commands: np.ndarray) -> None:
        """Wheel commands (W, R, 2), (left, right) in [-1, 1], for every robot the heuristic leaves free."""
        commands = np.asarray(commands, dtype=np.float64)
        if commands.shape != self._commands.shape:
            raise ValueError(f"commands must have shape {self._commands.shape}, got {commands.shape}")
        if not _take_commands(commands, self._commands):
            raise ValueError("wheel commands must be finite and within [-1, 1]")

    def step(self) -> None:
        """Advance every unfinished world by one control step."""
        t0 = time.perf_counter()
        if self._n_live == 0:
            return
        if self._n_live != len(self._live_view):  # a world finished: the kernels left the rest in front
            self._live_view = self._live[: self._n_live]
        live = self._live_view
        k = 0
        if self.sim.drive.shuffled_order:
            # Every live world has taken as many steps; each world's stream is drawn a block at a time
            # (the same numbers as one draw per step).
            k = self._live_steps % _ORDER_BLOCK
            if k == 0:
                for w in live:
                    self._order_draws[w] = self._order_rngs[w].random((_ORDER_BLOCK, self.n_robots))
        self._live_steps += 1
        drive_step(self._drive, self._drive_arrays, k)
        physics = self._physics.advance(live, self._velocity, self._spin, **self._advance)
        failed = self._physics.state(live, self._state, self._kept_poses)
        bad = live[self._physics.non_finite[live]] if failed else ()  # before _tally rewrites the list
        released, self._n_live = _tally(self._tally, self._tally_arrays, live)
        for w in bad:
            self.failures[w] = f"non-finite physics state at control step {int(self.steps[w])}"
        if released:
            for w, r, m in self._releases[:released]:
                self.worlds[w].release(int(r), int(m))
        if self.sim.pickup.guidance and pickups(self._pickup, self._pickup_arrays):
            self._join_pickups()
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
            robots=self._state[w, :n, :POSE_WIDTH].copy(),
            resources=self._state[w, n:, :POSE_WIDTH].copy(),
            sides=self.sides.copy(),
            status=self.status[w].copy(),
            attached=self.attached[w].copy(),
            morphology=self.morphologies[w],
        )

    # ----------------------------------------------------------------- pieces of a step
    def _join_pickups(self) -> None:
        """The joints of the pickups the step's pickup test found."""
        moved = set()
        for w, r in zip(*np.nonzero(self._picked[..., PICK_RESOURCE] >= 0), strict=True):
            self._join(int(w), int(r), *(int(v) for v in self._picked[w, r]))
            moved.add(int(w))
        for w in moved:
            self._reread(w)

    def attach(self, w: int, robot: int, resource: int, side: int, slot: int = -1) -> None:
        """Join a robot to a resource as a pickup does, at ``slot`` (-1: the middle) of ``side``
        (neatm.sim.pickup.LEFT ... BOTTOM), whatever the pickup field sees (scripted scenes)."""
        if self.attached[w, robot] >= 0:
            raise ValueError(f"robot {robot} of world {w} already holds resource {self.attached[w, robot]}")
        if self.sim.pickup.sticky_side:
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


@njit(cache=True)
def _take_commands(commands, out):
    """Copies ``commands`` into ``out`` when every one lies in [-1, 1] (NaN does not); else False and
    ``out`` untouched."""
    for w in range(commands.shape[0]):
        for r in range(commands.shape[1]):
            for c in range(commands.shape[2]):
                if not abs(commands[w, r, c]) <= 1.0:
                    return False
    out[:] = commands
    return True


class TallySettings(NamedTuple):
    """What ``_tally`` reads of a batch's configs."""

    target_depth: float
    max_steps: int


class TallyArrays(NamedTuple):
    """The arrays ``_tally`` reads and writes, each a batch's own, written in place."""

    non_finite: np.ndarray  # (W,) bool: the step left a value that is not finite (the world fails)
    resources: np.ndarray  # (W, M, >=3)
    half_sides: np.ndarray  # (M,)
    attached: np.ndarray  # (W, R), in/out
    status: np.ndarray  # (W, M), in/out
    collected_by: np.ndarray  # (W, M), in/out
    holders: np.ndarray  # (W, M), in/out
    sticky: np.ndarray  # (W, M), in/out
    taken: np.ndarray  # (W, M, slots), in/out
    steps: np.ndarray  # (W,), in/out
    done: np.ndarray  # (W,), in/out
    active: np.ndarray  # out (W,): still running when the pickup test comes
    available: np.ndarray  # out (W, M): may be picked up (not collected)
    releases: np.ndarray  # out (W * R, 3): world, robot, resource of each joint to remove, in order
    still: np.ndarray  # out (W,): the worlds still running, in order, in front


@njit(cache=True)
def _tally(settings, arrays, live):
    """The step's bookkeeping after the physics of the worlds ``live``: steps, failures, collected when
    wholly inside the target area and uncollected once any part leaves (4.1.1; the wall bounds the area's
    other sides, only its inner edge can be crossed), the holders of a collected resource released, then
    done. ``settings`` is a TallySettings, ``arrays`` a TallyArrays. Returns how many joints to remove and
    how many worlds still run."""
    target_depth, a = settings.target_depth, arrays
    non_finite, resources, half_sides, attached = a.non_finite, a.resources, a.half_sides, a.attached
    status, collected_by, holders, sticky, taken = a.status, a.collected_by, a.holders, a.sticky, a.taken
    steps = a.steps
    done, active, available, releases, still = a.done, a.active, a.available, a.releases, a.still
    for w in live:
        steps[w] += 1
        if non_finite[w]:
            done[w] = True
    n = 0
    for w in range(status.shape[0]):
        active[w] = not done[w]
        if done[w]:
            continue
        collected = 0
        for m in range(status.shape[1]):
            y = resources[w, m, Y]
            # |cos| + |sin| >= 1: a centre more than a half side beyond the edge is not inside, whatever
            # the angle (the margin covers the rounding of the exact test), and needs no trigonometry.
            inside = y + half_sides[m] * 0.999999 <= target_depth
            if inside:
                angle = resources[w, m, ANGLE]
                reach = half_sides[m] * (abs(math.cos(angle)) + abs(math.sin(angle)))
                inside = y + reach <= target_depth
            if status[w, m] == COLLECTED and not inside:
                status[w, m] = PUSHED_OUT
            elif status[w, m] != COLLECTED and inside:
                count = 0
                for r in range(attached.shape[1]):
                    if attached[w, r] == m:
                        releases[n, 0], releases[n, 1], releases[n, 2] = w, r, m
                        n += 1
                        count += 1
                        attached[w, r] = -1
                collected_by[w, m] = count
                status[w, m] = COLLECTED
                holders[w, m] = 0
                sticky[w, m] = -1
                taken[w, m, :] = False
            available[w, m] = status[w, m] != COLLECTED
            collected += status[w, m] == COLLECTED
        # The pickup test still runs for a world that finishes now (``active``).
        done[w] = steps[w] >= settings.max_steps or collected == status.shape[1]
    running = 0
    for w in range(done.shape[0]):
        if not done[w]:
            still[running] = w
            running += 1
    return n, running
