"""One world's top-down pymunk physics: arena, robots, resources, ground friction, the pickup joints.

Seen from above there is no gravity. Ground friction is the pivot/gear idiom of pymunk's tank example (and
ARGoS's 2D engine): a body is tied to the static body by a PivotJoint and a GearJoint with ``max_bias`` 0
and ``max_force`` the Coulomb limit, which gives exact static friction and kinetic friction above it; where
static and kinetic limits differ (the original's TopDownFrictionJoint) the limits are switched between
control steps (``NativeWorlds.advance``). With the kinematic drive each robot is tied the same way to a
kinematic control body whose velocity the drive sets once per control step (the joints' limits are the
wheels' force and torque); with the force drive the drive sets the robot's own velocity (its impulses and
the wheels' force over the step) and the robot has its own ground friction. State goes in and out through
``pymunk.batch``'s record iterators, for all worlds of a batch in one compiled call (``native.py``),
never one attribute at a time.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as pb
from pymunk._chipmunk_cffi import lib as _chipmunk

from .config import Drive, Joint, Placement, SimConfig, TaskConfig

#: Rotational friction of a uniformly loaded square of side a is k * a * (friction force): k = 0.383.
_SQUARE_SPIN_FRICTION = 0.3826
_WALL_THICKNESS = 0.5
#: The original welds a robot's front point, 1 cm ahead of its rim, to the face (facts sheet (b), Joint).
WELD_GAP = 0.01
#: Collision types (and material indices) of robots, resources and walls.
ROBOT, RESOURCE, WALL = 0, 1, 2
_VELOCITY_FIELDS = pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_FORCE_FIELDS = pb.BodyFields.FORCE | pb.BodyFields.TORQUE
_STATE_FIELDS = pb.BodyFields.POSITION | pb.BodyFields.ANGLE | _VELOCITY_FIELDS
_LAYOUT = pb.get_body_layout(_STATE_FIELDS)
_STRIDE = _LAYOUT.float_stride
_VEL = _LAYOUT[pb.BodyFields.VELOCITY][0]
#: Where x, y, angle, vx, vy and spin lie in the records ``World.read`` copies out.
STATE_COLUMNS = np.array(
    [
        _LAYOUT[pb.BodyFields.POSITION][0],
        _LAYOUT[pb.BodyFields.POSITION][0] + 1,
        _LAYOUT[pb.BodyFields.ANGLE][0],
        _VEL,
        _VEL + 1,
        _LAYOUT[pb.BodyFields.ANGULAR_VELOCITY][0],
    ]
)
# read() copies (vx, vy, spin) as one block and drive() writes such records; pymunk documents the packing
# order, this guards against a change.
_VELOCITY_LAYOUT = dict(pb.get_body_layout(_VELOCITY_FIELDS).fields)
_FORCE_LAYOUT = dict(pb.get_body_layout(_FORCE_FIELDS).fields)
if (
    _LAYOUT[pb.BodyFields.ANGULAR_VELOCITY][0] != _VEL + 2
    or _VELOCITY_LAYOUT != {pb.BodyFields.VELOCITY: (0, 2), pb.BodyFields.ANGULAR_VELOCITY: (2, 1)}
    or _FORCE_LAYOUT != {pb.BodyFields.FORCE: (0, 2), pb.BodyFields.TORQUE: (2, 1)}
):
    raise ImportError("this pymunk packs batch records differently; neatm.sim.physics needs updating")


class PlacementError(RuntimeError):
    """The arena is too crowded to place every robot and resource without overlap."""


_TRIES = 10_000


def place(rng: np.random.Generator, sim: SimConfig, task: TaskConfig) -> tuple[np.ndarray, np.ndarray]:
    """Random non-overlapping start poses outside the target area: (resources (M, 3), robots (R, 3)).

    Each row is (x, y, angle), resources in the task's order (large first). ``sim.placement.rule`` picks the
    rule (see sim.placement.rule).
    """
    sides = np.array(sim.arena.resource_sides())[task.resource_sizes()]
    if sim.placement.rule is Placement.boxes:
        return _place_boxes(rng, sim, sides, task.n_robots)
    radii = np.concatenate([sides / math.sqrt(2), np.full(task.n_robots, sim.arena.robot_radius)])
    centers = np.zeros((len(radii), 2))
    for i, r in enumerate(radii):
        for _ in range(_TRIES):
            x = rng.uniform(r, sim.arena.arena_size - r)
            y = rng.uniform(sim.arena.target_depth + r, sim.arena.arena_size - r)
            d = np.hypot(centers[:i, 0] - x, centers[:i, 1] - y)
            if np.all(d >= radii[:i] + r + sim.placement.placement_gap):
                centers[i] = x, y
                break
        else:
            raise PlacementError(f"could not place object {i} of {len(radii)} without overlap")
    angles = rng.uniform(-math.pi, math.pi, len(radii))
    poses = np.column_stack([centers, angles])
    m = len(sides)
    return poses[:m], poses[m:]


def _place_boxes(rng: np.random.Generator, sim: SimConfig, sides: np.ndarray, n_robots: int):
    """The original's rule: robots, then resources small to large, each on a padded axis-aligned box
    that overlaps neither the boxes placed so far nor the target area's (facts sheet (a), Placement)."""
    size, gap = sim.arena.arena_size, sim.placement.placement_gap
    boxes = [(0.0, 0.0, size, sim.arena.target_depth)]  # (x0, y0, x1, y1); the target area comes first

    def free(x, y, w, h):
        return all(
            x + w / 2 < b[0] or x - w / 2 > b[2] or y + h / 2 < b[1] or y - h / 2 > b[3] for b in boxes
        )

    def pose(what: str, width, turn_each_try: bool, margin: float = 0.5) -> tuple[float, float, float]:
        """A free pose (x, y, angle) for a square box ``width(angle)`` wide, its centre at least ``margin``
        widths from the walls; its box joins the placed ones. A robot keeps the heading drawn first
        through its retries, a resource draws one each try (this order of draws fixes a seed's layout)."""
        angle = rng.uniform(-math.pi, math.pi)
        for attempt in range(_TRIES):
            if turn_each_try and attempt:
                angle = rng.uniform(-math.pi, math.pi)
            w = width(angle)
            x, y = rng.uniform(margin * w, size - margin * w, 2)
            if free(x, y, w, w):
                boxes.append((x - w / 2, y - w / 2, x + w / 2, y + w / 2))
                return x, y, angle
        raise PlacementError(f"could not place {what} without overlap")

    d = 2 * sim.arena.robot_radius + gap
    robots = np.zeros((n_robots, 3))
    for i in range(n_robots):
        robots[i] = pose(f"robot {i} of {n_robots}", lambda _: d, False)
    resources = np.zeros((len(sides), 3))
    for i in reversed(range(len(sides))):  # the task lists them large first
        resources[i] = pose(
            f"resource {i} of {len(sides)}",
            lambda angle, side=sides[i]: side * (abs(math.sin(angle)) + abs(math.cos(angle))) + gap,
            True,
            1.0 if sim.placement.placement_wall_quirk else 0.5,
        )
    return resources, robots


def spin_friction(sim: SimConfig, side: float, mass: float) -> tuple[float, float]:
    """A resource's ground friction torque limits (static, kinetic), N m."""
    static, kinetic = sim.physics.resource_spin_friction_static, sim.physics.resource_spin_friction_kinetic
    return (
        _SQUARE_SPIN_FRICTION * side * sim.physics.resource_friction_static * mass
        if static is None
        else static * mass,
        _SQUARE_SPIN_FRICTION * side * sim.physics.resource_friction_kinetic * mass
        if kinetic is None
        else kinetic * mass,
    )


def _restitution(sim: SimConfig) -> tuple[list[float], dict[tuple[int, int], float]]:
    """Shape elasticities and the pairs a callback must correct, for Box2D's max(a, b) rule.

    pymunk multiplies the two shapes' values. Robots meet everything, so the shape values make every
    robot pair right (robot: its own value, others: the robot pair's over it); the rarer pairs whose
    product is still wrong (e.g. resource on resource in the original) are corrected before each solve.
    """
    e = [sim.physics.robot_restitution, sim.physics.resource_restitution, sim.physics.wall_restitution]
    pair = {(a, b): max(e[a], e[b]) for a in range(3) for b in range(a, 3) if (a, b) != (WALL, WALL)}
    if e[ROBOT] > 0:
        shape = [e[ROBOT]] + [pair[(ROBOT, k)] / e[ROBOT] for k in (RESOURCE, WALL)]
    else:
        shape = [math.sqrt(pair[(k, k)]) if k != WALL else e[WALL] for k in range(3)]
    fix = {ab: v for ab, v in pair.items() if not math.isclose(shape[ab[0]] * shape[ab[1]], v)}
    return shape, fix


def _set_restitution(value: float):
    def pre_solve(arbiter, space, data):
        arbiter.restitution = value

    return pre_solve


class World:
    """The pymunk space of one episode: its bodies, shapes and joints (a batch reads and drives them in
    bulk through ``native.NativeWorlds``).

    Body rows (``pymunk.batch`` order) are robots, then resources, then (kinematic drive) the control
    bodies, then the static body; the order is checked at construction. Sleeping is off, so the order
    never changes. ``ground`` lists the bodies with ground friction by row (robots with the force drive,
    then resources); ``friction_limits`` their (static, kinetic) x (force, torque) limits.
    """

    def __init__(self, sim: SimConfig, task: TaskConfig, resources: np.ndarray, robots: np.ndarray):
        self.sim = sim
        self.n_robots = len(robots)
        self.n_resources = len(resources)
        space = pymunk.Space()
        space.iterations = sim.physics.solver_iterations
        space.collision_slop = sim.physics.collision_slop
        if sim.physics.collision_bias is not None:
            space.collision_bias = sim.physics.collision_bias
        # Box2D damps v /= 1 + c dt per step; pymunk multiplies by damping ** dt.
        dt = 1.0 / sim.physics.physics_hz
        space.damping = (1.0 / (1.0 + sim.physics.damping * dt)) ** (1.0 / dt)
        self.space = space
        elasticity, fixes = _restitution(sim)
        for (a, b), value in fixes.items():
            space.on_collision(a + 1, b + 1, pre_solve=_set_restitution(value))

        def material(shape: pymunk.Shape, kind: int, friction: float) -> None:
            shape.friction = math.sqrt(friction)  # pymunk multiplies the two shapes': sqrt(a b), Box2D's
            shape.elasticity = elasticity[kind]
            shape.collision_type = kind + 1  # 0 is pymunk's default type
            space.add(shape)

        ground: list[tuple[pymunk.Body, float, float, float, float]] = []  # body, limits (fs, fk, ts, tk)
        force_drive = sim.drive.model is Drive.force
        self.robots: list[pymunk.Body] = []
        r = sim.arena.robot_radius
        for x, y, a in robots:
            body = pymunk.Body(sim.arena.robot_mass, pymunk.moment_for_circle(sim.arena.robot_mass, 0, r))
            body.position = (x, y)
            body.angle = a
            space.add(body)
            material(pymunk.Circle(body, r), ROBOT, sim.physics.robot_friction)
            self.robots.append(body)
            if force_drive:
                m = sim.arena.robot_mass
                ground.append((
                    body, sim.physics.robot_friction_static * m, sim.physics.robot_friction_kinetic * m,
                    sim.physics.robot_spin_friction_static * m, sim.physics.robot_spin_friction_kinetic * m,
                ))  # fmt: skip

        self.resources: list[pymunk.Body] = []
        sizes = task.resource_sizes()
        for (x, y, a), size in zip(resources, sizes, strict=True):
            side, mass = sim.arena.resource_sides()[size], sim.arena.resource_masses()[size]
            body = pymunk.Body(mass, pymunk.moment_for_box(mass, (side, side)))
            body.position = (x, y)
            body.angle = a
            space.add(body)
            material(
                pymunk.Poly.create_box(body, (side, side), radius=sim.physics.polygon_skin),
                RESOURCE,
                sim.physics.resource_friction,
            )
            self.resources.append(body)
            ts, tk = spin_friction(sim, side, mass)
            ground.append(
                (
                    body,
                    sim.physics.resource_friction_static * mass,
                    sim.physics.resource_friction_kinetic * mass,
                    ts,
                    tk,
                )
            )

        self.controls: list[pymunk.Body] = []
        if not force_drive:
            for body in self.robots:
                control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
                control.position = body.position
                control.angle = body.angle
                space.add(control)
                self._tie(control, body, sim.arena.drive_force, sim.arena.drive_torque)
                self.controls.append(control)

        # Walls are thick segments outside the arena, so their inner faces lie exactly on its edges.
        s, t = sim.arena.arena_size, _WALL_THICKNESS / 2
        skin = sim.physics.polygon_skin  # the inner faces move in by the skin
        for a, b in (
            ((-t, -t), (s + t, -t)),
            ((-t, s + t), (s + t, s + t)),
            ((-t, -t), (-t, s + t)),
            ((s + t, -t), (s + t, s + t)),
        ):
            material(pymunk.Segment(space.static_body, a, b, t + skin), WALL, sim.physics.wall_friction)

        # Every body starts static: its static limits hold until it moves (NativeWorlds.advance).
        k = 1.0 if sim.physics.friction_before_solve else sim.physics.static_friction_scale
        limits = [[[fs * k, ts * k], [fk, tk]] for _, fs, fk, ts, tk in ground]
        self.friction_limits = np.array(limits).reshape(-1, 2, 2)  # (bodies, static/kinetic, force/torque)
        #: Mass and moment of inertia of each ground-tied body (sim.physics.friction_before_solve).
        self.ground_inertia = np.array([[g[0].mass, g[0].moment] for g in ground]).reshape(-1, 2)
        if sim.physics.friction_between_contacts:  # the drive kernel sets the pivots' limits each step
            # (the gears, left at 0, stay out of the space: solving them would cost and change nothing)
            self.ground = [self._tie(space.static_body, g[0], 0.0, 0.0, gear=False) for g in ground]
        elif sim.physics.friction_before_solve:  # the drive kernel applies it: no joints
            self.ground = []
        else:
            self.ground = [self._tie(space.static_body, g[0], *limits[i][0]) for i, g in enumerate(ground)]

        self.n_bodies = self._check_order()
        self.joints: dict[tuple[int, int], list[pymunk.Constraint]] = {}

    def _tie(
        self, anchor: pymunk.Body, body: pymunk.Body, max_force: float, max_torque: float, gear: bool = True
    ):
        """A pivot and a gear from ``anchor`` to ``body`` (the gear made but not added without ``gear``)."""
        pivot = pymunk.PivotJoint(anchor, body, (0, 0), (0, 0))
        spin = pymunk.GearJoint(anchor, body, 0.0, 1.0)
        for joint, limit in ((pivot, max_force), (spin, max_torque)):
            joint.max_bias = 0.0  # velocity constraint only: friction, not a spring back to the start
            joint.max_force = limit
        self.space.add(*((pivot, spin) if gear else (pivot,)))
        return pivot, spin

    def _check_order(self) -> int:
        buffer = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, buffer)
        ids = np.frombuffer(buffer.int_buf(), dtype=np.uintp)
        expected = [b.id for b in self.robots + self.resources + self.controls]
        if list(ids[: len(expected)]) != expected:
            raise RuntimeError("pymunk.batch body order is not robots, resources, controls")
        return len(ids)

    def step(self, substeps: int, dt: float) -> None:
        """``substeps`` physics steps of this space alone (a batch steps all its worlds natively).

        Chipmunk's step is called directly: pymunk's ``Space.step`` adds only bookkeeping for bodies and
        shapes added or removed from callbacks, which neatm's callbacks never do.
        """
        space = self.space._space
        for _ in range(substeps):
            _chipmunk.cpSpaceStep(space, dt)

    def attach(self, robot: int, resource: int, anchor: tuple[float, float], side_angle: float) -> None:
        """Join a robot to a resource (the pickup heuristic's joint, ``sim.pickup.joint``).

        ``tow_bar``: the report does not say which joint; a pin between the two centres at their current
        distance transmits pulls and pushes but no torque, so the robot can turn on the spot and several
        robots' pulls add up without twisting the resource. The pair does not collide: the bar keeps them
        apart, and contact friction would stop the robot turning.
        ``weld``: the original's. The robot is snapped to face the side square (its heading the
        resource's angle plus ``side_angle``) with its front point on ``anchor`` (resource frame), then
        pinned there and geared to the resource's angle; the pair still collides.
        """
        body, res = self.robots[robot], self.resources[resource]
        if self.sim.pickup.joint is Joint.tow_bar:
            joints = [pymunk.PinJoint(body, res)]
        else:
            front = self.sim.arena.robot_radius + WELD_GAP
            body.angle = res.angle + side_angle
            body.position = res.local_to_world(anchor) - pymunk.Vec2d(front, 0).rotated(body.angle)
            joints = [
                pymunk.PivotJoint(res, body, anchor, (front, 0)),
                pymunk.GearJoint(res, body, side_angle, 1.0),
            ]
        for joint in joints:
            if self.sim.pickup.pickup_max_force is not None:
                joint.max_force = self.sim.pickup.pickup_max_force
            joint.collide_bodies = self.sim.pickup.joint is Joint.weld
            self.space.add(joint)
        self.joints[(robot, resource)] = joints

    def release(self, robot: int, resource: int) -> None:
        self.space.remove(*self.joints.pop((robot, resource)))
