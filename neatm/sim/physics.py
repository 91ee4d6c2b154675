"""One world's top-down pymunk physics: arena, robots with a differential drive, resources with friction.

Seen from above there is no gravity. Ground friction is the pivot/gear idiom of pymunk's tank example (and
ARGoS's 2D engine): each resource is tied to the static body by a PivotJoint and a GearJoint with
``max_bias`` 0 and ``max_force`` the Coulomb limit, which gives exact static friction and kinetic friction
above it. Each robot is tied the same way to a kinematic control body whose velocity the drive sets once
per control step; the joints' force limits are the wheels' force and torque (they are also the robot's
grip on the ground). State goes in and out through ``pymunk.batch``, never one attribute at a time.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as pb

from .config import SimConfig, TaskConfig

#: Rotational friction of a uniformly loaded square of side a is k * a * (friction force): k = 0.383.
_SQUARE_SPIN_FRICTION = 0.3826
_WALL_THICKNESS = 0.5
_VELOCITY_FIELDS = pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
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
if _LAYOUT[pb.BodyFields.ANGULAR_VELOCITY][0] != _VEL + 2 or _VELOCITY_LAYOUT != {
    pb.BodyFields.VELOCITY: (0, 2),
    pb.BodyFields.ANGULAR_VELOCITY: (2, 1),
}:
    raise ImportError("this pymunk packs batch records differently; neatm.sim.physics needs updating")


class PlacementError(RuntimeError):
    """The arena is too crowded to place every robot and resource without overlap."""


def place(rng: np.random.Generator, sim: SimConfig, task: TaskConfig) -> tuple[np.ndarray, np.ndarray]:
    """Random non-overlapping start poses outside the target area: (resources (M, 3), robots (R, 3)).

    Each row is (x, y, angle). Resources are placed first, largest first, then robots; overlap is judged on
    bounding circles with a 5 cm gap.
    """
    sides = np.array(sim.resource_sides())[task.resource_sizes()]
    radii = np.concatenate([sides / math.sqrt(2), np.full(task.n_robots, sim.robot_radius)])
    centers = np.zeros((len(radii), 2))
    gap = 0.05
    for i, r in enumerate(radii):
        for _ in range(10_000):
            x = rng.uniform(r, sim.arena_size - r)
            y = rng.uniform(sim.target_depth + r, sim.arena_size - r)
            d = np.hypot(centers[:i, 0] - x, centers[:i, 1] - y)
            if np.all(d >= radii[:i] + r + gap):
                centers[i] = x, y
                break
        else:
            raise PlacementError(f"could not place object {i} of {len(radii)} without overlap")
    angles = rng.uniform(-math.pi, math.pi, len(radii))
    poses = np.column_stack([centers, angles])
    m = len(sides)
    return poses[:m], poses[m:]


class World:
    """The pymunk space of one episode and the bulk read/write of its bodies.

    Body rows (``pymunk.batch`` order) are robots, then resources, then control bodies, then the static
    body; the order is checked at construction. Sleeping is off, so the order never changes.
    """

    def __init__(self, sim: SimConfig, task: TaskConfig, resources: np.ndarray, robots: np.ndarray):
        self.sim = sim
        self.n_robots = len(robots)
        self.n_resources = len(resources)
        space = pymunk.Space()
        space.iterations = sim.solver_iterations
        space.collision_slop = sim.collision_slop
        space.damping = 1.0  # no drag: all resistance is the friction joints'
        self.space = space
        shape_friction = math.sqrt(sim.contact_friction)  # pymunk multiplies the two shapes' frictions

        self.robots: list[pymunk.Body] = []
        r = sim.robot_radius
        for x, y, a in robots:
            body = pymunk.Body(sim.robot_mass, pymunk.moment_for_circle(sim.robot_mass, 0, r))
            body.position = (x, y)
            body.angle = a
            shape = pymunk.Circle(body, r)
            shape.friction = shape_friction
            space.add(body, shape)
            self.robots.append(body)

        self.resources: list[pymunk.Body] = []
        sizes = task.resource_sizes()
        for (x, y, a), size in zip(resources, sizes, strict=True):
            side, mass = sim.resource_sides()[size], sim.resource_masses()[size]
            body = pymunk.Body(mass, pymunk.moment_for_box(mass, (side, side)))
            body.position = (x, y)
            body.angle = a
            shape = pymunk.Poly.create_box(body, (side, side), radius=0.0)
            shape.friction = shape_friction
            space.add(body, shape)
            self.resources.append(body)
            limit = sim.ground_friction * mass
            self._tie(space.static_body, body, limit, _SQUARE_SPIN_FRICTION * side * limit)

        self.controls: list[pymunk.Body] = []
        for body in self.robots:
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = body.position
            control.angle = body.angle
            space.add(control)
            self._tie(control, body, sim.drive_force, sim.drive_torque)
            self.controls.append(control)

        # Walls are thick segments outside the arena, so their inner faces lie exactly on its edges.
        s, t = sim.arena_size, _WALL_THICKNESS / 2
        for a, b in (
            ((-t, -t), (s + t, -t)),
            ((-t, s + t), (s + t, s + t)),
            ((-t, -t), (-t, s + t)),
            ((s + t, -t), (s + t, s + t)),
        ):
            shape = pymunk.Segment(space.static_body, a, b, t)
            shape.friction = shape_friction
            space.add(shape)

        self._state = pb.Buffer()
        n_bodies = self._check_order()
        # What drive() writes: every body's (vx, vy, spin) as read() found it, the controls' changed.
        self._velocities = np.zeros((n_bodies, 3))
        self._velocity_buffer = pb.Buffer()
        self._velocity_buffer.set_float_buf(self._velocities.reshape(-1))
        self.joints: dict[tuple[int, int], pymunk.Constraint] = {}

    def _tie(self, anchor: pymunk.Body, body: pymunk.Body, max_force: float, max_torque: float) -> None:
        pivot = pymunk.PivotJoint(anchor, body, (0, 0), (0, 0))
        gear = pymunk.GearJoint(anchor, body, 0.0, 1.0)
        for joint, limit in ((pivot, max_force), (gear, max_torque)):
            joint.max_bias = 0.0  # velocity constraint only: friction, not a spring back to the start
            joint.max_force = limit
        self.space.add(pivot, gear)

    def _check_order(self) -> int:
        self._state.clear()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, self._state)
        ids = np.frombuffer(self._state.int_buf(), dtype=np.uintp)
        expected = [b.id for b in self.robots + self.resources + self.controls]
        if list(ids[: len(expected)]) != expected:
            raise RuntimeError("pymunk.batch body order is not robots, resources, controls")
        return len(ids)

    def read(self, out: np.ndarray) -> None:
        """Copy the robots' then the resources' records into ``out`` ((R + M, 6), columns in
        ``STATE_COLUMNS`` order), and keep every body's velocity for the next ``drive``."""
        self._state.clear()
        pb.get_space_bodies(self.space, _STATE_FIELDS, self._state)
        rows = np.frombuffer(self._state.float_buf()).reshape(-1, _STRIDE)
        out[:] = rows[: self.n_robots + self.n_resources]
        self._velocities[:] = rows[:, _VEL : _VEL + 3]

    def drive(self, velocity: np.ndarray, spin: np.ndarray) -> None:
        """Set the control bodies' velocity ((R, 2)) and spin ((R,)). Valid right after ``read``.

        pymunk.batch writes every body, so the others get back the velocities ``read`` found.
        """
        v = self._velocities
        c = self.n_robots + self.n_resources
        v[c : c + self.n_robots, :2] = velocity
        v[c : c + self.n_robots, 2] = spin
        pb.set_space_bodies(self.space, _VELOCITY_FIELDS, self._velocity_buffer)

    def step(self, substeps: int, dt: float) -> None:
        step = self.space.step
        for _ in range(substeps):
            step(dt)

    def attach(self, robot: int, resource: int) -> None:
        """Join a robot to a resource (the pickup heuristic's joint).

        The report does not say which joint; neatm uses a tow bar between the two centres (a PinJoint at
        the current distance): it transmits pulls and pushes but no torque, so the robot can turn on the
        spot and several robots' pulls add up without twisting the resource. The joined pair does not
        collide: the bar keeps them apart, and contact friction would stop the robot turning.
        """
        joint = pymunk.PinJoint(self.robots[robot], self.resources[resource])
        joint.max_force = self.sim.pickup_max_force
        joint.collide_bodies = False
        self.space.add(joint)
        self.joints[(robot, resource)] = joint

    def release(self, robot: int, resource: int) -> None:
        self.space.remove(self.joints.pop((robot, resource)))
