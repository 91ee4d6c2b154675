"""Configuration of the foraging world (`SimConfig`, in parts) and of the task (`TaskConfig`).

`SimConfig` is the composition of small parts, one per piece of the world that reads it: the arena and
its bodies (tables 1-3), the physics (materials, friction, damping, rate, solver), the placement, the
drive, the sensors and the pickup heuristic. Defaults are the report's values with the table cited;
where the report is silent the default is documented here, each field's comment saying where its figure
comes from. Every value here is neatm's as it was before the two worlds (the ``neatm`` preset);
conf/world/original.yaml and conf/world/report.yaml set the two readings (docs/worlds.md).

Each field's range sits beside it (``ranged``) and one routine checks them all (``check_fields``); a part
checks what ties its fields together, ``SimConfig`` what ties parts together. The parts are plain
(not frozen) dataclasses: OmegaConf makes a frozen dataclass a read-only node, which Hydra's overrides
could not set. Importing this module loads neither pymunk nor numba.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Optional  # OmegaConf reads Optional[...], not X | None

from neatm.checks import check_fields, check_number, ranged

#: The ranges most fields declare (``ranged``'s bounds).
POSITIVE = {"low": 0.0, "low_open": True}
NON_NEGATIVE = {"low": 0.0}
SHARE = {"low": 0.0, "high": 1.0}

#: Standard gravity, for the original's friction coefficients (its limits are mu m g; facts sheet (a)).
G = 9.81


# Lower-case member names: OmegaConf reads enums by name, so YAML says `drive: force`.
class Drive(StrEnum):
    kinematic = "kinematic"  # neatm: a kinematic control body pulls the robot along its wheel arc
    force = "force"  # the original: one force per wheel, a torque ramp, the robot's own ground friction


class Joint(StrEnum):
    tow_bar = "tow_bar"  # neatm: a pin between the two centres, no torque, the pair does not collide
    weld = "weld"  # the original: robot welded square to the face at an anchor, the pair still collides


class Steering(StrEnum):
    turn_to_target = "turn_to_target"  # neatm: turn in place toward the target area, then drive
    quadrant = "quadrant"  # the original: its four-quadrant wheel rule toward a compass heading


class Placement(StrEnum):
    circles = "circles"  # neatm: resources (large first) then robots, bounding circles, outside the area
    boxes = "boxes"  # the original: robots then resources (small first), padded axis-aligned boxes


# Enum members are lower-case: OmegaConf reads enums by name, so YAML says `triangle`.
class Response(StrEnum):
    """A positioned sensor's reading of the nearest distance d (see Sensors.ir_response)."""

    linear = "linear"  # 1 - max(d, blind) / range
    span = "span"  # 1 at or inside the blind distance, else 1 - (d - blind) / (range - blind)
    gamma = "gamma"  # min(6.64 x Gamma(2.5, 2) pdf at d in mm, 1)


class FieldShape(StrEnum):
    """A positioned sensor's field (see Sensors.sensor_field)."""

    cone = "cone"
    triangle = "triangle"


class Sensing(StrEnum):
    """How an object in a field is measured: its exact nearest point, or the original's rule."""

    exact = "exact"
    original = "original"


class BottomResponse(StrEnum):
    """The bottom sensor's reading (see Sensors.bottom_response)."""

    step = "step"
    gamma = "gamma"


@dataclass
class ArenaConfig:
    """The arena (table 1) and its bodies: robots (table 3) and resources (table 2)."""

    # Table 1: 20 x 20 m arena, 20 x 4 m target area along one wall (neatm puts it along y = 0).
    arena_size: float = ranged(20.0, **POSITIVE)
    target_depth: float = ranged(4.0, **POSITIVE)
    # Table 3: Khepera-like robots.
    robot_diameter: float = ranged(0.30, **POSITIVE)
    robot_mass: float = ranged(0.7, **POSITIVE)
    wheel_diameter: float = ranged(0.06, **POSITIVE)
    motor_torque: float = ranged(0.075, **POSITIVE)  # N m per wheel
    max_speed: float = ranged(0.5, **POSITIVE)  # m/s
    #: Not in the report: Khepera III proportions scaled to a 30 cm body; gives a 5 rad/s top turn rate.
    axle_length: float = ranged(0.20, **POSITIVE)
    # Table 2: square resources, side (m) and mass (kg) per size; values are the task's (equation 5).
    small_side: float = ranged(0.40, **POSITIVE)
    small_mass: float = ranged(1.0, **POSITIVE)
    medium_side: float = ranged(0.60, **POSITIVE)
    medium_mass: float = ranged(3.0, **POSITIVE)
    large_side: float = ranged(0.80, **POSITIVE)
    large_mass: float = ranged(6.0, **POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self, "arena")
        check_number("arena.target_depth", self.target_depth, high=self.arena_size / 2)

    @property
    def robot_radius(self) -> float:
        return self.robot_diameter / 2

    @property
    def robot_inertia(self) -> float:
        """A uniform disc's, 1/2 m r^2 (the original's 0.0079 kg m^2; facts sheet (a), Robot body)."""
        return self.robot_mass * self.robot_radius**2 / 2

    @property
    def drive_force(self) -> float:
        """Both wheels' torque at the wheel rim, N (table 3: 2 x 0.075 N m / 0.03 m = 5 N)."""
        return 2 * self.motor_torque / (self.wheel_diameter / 2)

    @property
    def drive_torque(self) -> float:
        """The wheels' force couple about the robot's centre, N m."""
        return self.drive_force * self.axle_length / 2

    @property
    def max_turn_rate(self) -> float:
        """Spin rate with the wheels at -1 and +1, rad/s."""
        return 2 * self.max_speed / self.axle_length

    def resource_sides(self) -> tuple[float, float, float]:
        return (self.small_side, self.medium_side, self.large_side)

    def resource_masses(self) -> tuple[float, float, float]:
        return (self.small_mass, self.medium_mass, self.large_mass)


@dataclass
class PhysicsConfig:
    """Materials, ground friction, damping, the step rate and the solver (facts sheet (a)); read by
    ``physics.World`` and the drive phase's friction switch."""

    # Every value below is neatm's as it was before the two worlds (``SimConfig()``); conf/world/original.yaml
    # and conf/world/report.yaml set the two readings (docs/worlds.md, "Two worlds").
    #: Ground friction of a resource, N per kg, before it moves (static) and while it slides (kinetic).
    #: Report: "simplified friction" (4.1.6), table 2's one/two/three robots. neatm: 2.0 for both, the
    #: middle of the band (5 N drive / 3..2 N per kg) where the table-2 rule holds sharply. Original: a
    #: TopDownFrictionJoint of 0.6 g static and 0.1 g kinetic (5.886 / 0.981; facts sheet (a)).
    resource_friction_static: float = ranged(2.0, **NON_NEGATIVE)
    resource_friction_kinetic: float = ranged(2.0, **NON_NEGATIVE)
    #: Ground friction torque of a resource, N m per kg, static and kinetic. None: that of a uniformly
    #: loaded square, 0.383 x side x the force limit (neatm). Original: 0.05 g and 0.01 g (facts sheet (a)).
    resource_spin_friction_static: Optional[float] = ranged(None, **NON_NEGATIVE)  # noqa: UP045
    resource_spin_friction_kinetic: Optional[float] = ranged(None, **NON_NEGATIVE)  # noqa: UP045
    #: Ground friction of a robot, N per kg (force) and N m per kg (torque), static and kinetic: only the
    #: force drive uses it (the kinematic drive's control joint is the robot's grip). Report: silent.
    #: Original: 0.3 g / 0.2 g, torque 0.04 g / 0.06 g (facts sheet (a)).
    robot_friction_static: float = ranged(0.0, **NON_NEGATIVE)
    robot_friction_kinetic: float = ranged(0.0, **NON_NEGATIVE)
    robot_spin_friction_static: float = ranged(0.0, **NON_NEGATIVE)
    robot_spin_friction_kinetic: float = ranged(0.0, **NON_NEGATIVE)
    #: A body counts as static (its static limits apply for the step) while its velocity at the step's
    #: start, after the drive's force, is below both: 0.1 m/s and 0.1 rad/s in the original's joint
    #: (facts sheet (a)). JBox2D re-tests this in each of its velocity iterations; neatm once per control
    #: step, for the pymunk joints' force limits.
    static_speed: float = ranged(0.1, **NON_NEGATIVE)
    static_spin: float = ranged(0.1, **NON_NEGATIVE)
    #: The share of the static limits that holds against a push, in pymunk. Its joints clamp the
    #: impulse of a whole step; JBox2D's tests the static limit in each of its 6 velocity iterations
    #: against the force that would stop the body within dt/6, so a push breaks it loose far below the
    #: limit. 1/3 reproduces the facts sheet's emulated figures (one robot moves a small resource at
    #: about 0.4 m/s, a medium one needs two, three make a large one creep; see tests/sim). 1: exact
    #: Coulomb static friction (neatm, where static and kinetic are equal anyway).
    static_friction_scale: float = ranged(1.0, **NON_NEGATIVE)
    #: Where ground friction acts. False (neatm, world=report): pymunk joints in the solver (a pivot and a
    #: gear per body, limits switched between control steps); Chipmunk solves them after the contacts in
    #: every iteration, so they have the last word on each step's velocities. True: as the original's
    #: TopDownFrictionJoint, applied once to each body's velocity after the drive and before the solver
    #: (force drive only): static (the body stopped) while its velocity is below ``static_speed`` and
    #: ``static_spin`` and the force that would stop it within the step is below the static limit, else
    #: the kinetic limits (``static_friction_scale`` is not used). The contacts and joints then have the
    #: last word, as in JBox2D, which solves the friction joints before the contacts in each iteration:
    #: an impact's friction spin survives the step and welded pairs keep what the contact leaves them.
    #: Measured in the original, one velocity iteration gives the same figures as its 6
    #: (benchmarks/original/README.md), so one application stands for them.
    friction_before_solve: bool = False
    #: When the force drive's change reaches the solver. False: as a force (pymunk adds it to the velocity
    #: after computing its contacts' restitution from the velocities before it). True: as the velocity it
    #: leaves the robot with (written before the step; needs ``friction_before_solve``), so a contact's
    #: bounce sees this step's kick, as Box2D's does (it computes restitution after integrating forces):
    #: a robot pressed against a box bounces it off at restitution x its kick every step.
    kick_before_solve: bool = False
    #: With ``kick_before_solve``: where a kicked body moves in its step. False: pymunk moves each body
    #: (before it detects contacts and solves) with the velocity written, the kick included, so a robot
    #: pressed on a box sinks up to 10 cm into it. True: each body written is first moved back by what
    #: its velocity's change adds to that move, so it moves with the velocity the last solve left it, as
    #: Box2D's bodies do (it moves them after its solve); only the contacts and their restitution see
    #: the kick. neatm, world=report: False (unused).
    kick_keeps_positions: bool = False
    #: With ``friction_before_solve``: how the friction is found. False: one test over the whole step
    #: (static while the force that stops the body within the step is below the static limit, else the
    #: kinetic limit for the step). True: the original's TopDownFrictionJoint as JBox2D runs it, in
    #: ``solver_iterations`` passes of dt / solver_iterations (the joint's dt), each testing the static
    #: limit against the force that stops the body within the pass, kinetic at most its limit per pass,
    #: and static again from the pass that leaves the body below ``static_speed`` and ``static_spin``, so
    #: the passes left stop it (its bytecode, JBox2D fork 2.3.1-SNAPSHOT; PushTrace: a box slowing from
    #: 0.17 m/s is stopped within the step). neatm, world=report: False (unused).
    friction_per_iteration: bool = False
    #: With ``friction_per_iteration``: where the ground friction acts among the contacts. JBox2D solves its
    #: joints, then its contacts, in each of its velocity iterations, so a robot that bounces off a box in
    #: the first iteration meets its friction's other passes moving backwards (they push it forwards, and
    #: the contact hands that to the box), and a box a robot knocks off rest meets its kinetic friction in
    #: those passes (PushTrace, one robot and a medium box, MASON's order: a robot kicked into the moving
    #: box leaves it at 0.3755 m/s; friction found before the solve gives 0.314, a 1-D replay of JBox2D's
    #: iterations 0.3754). False: every pass before pymunk's solve, on the velocity the drive leaves. True:
    #: the linear friction's first pass there, the others' kinetic limit (x (solver_iterations - 1) /
    #: solver_iterations, or what stops the body where the passes alone would bring it to rest) as a pivot
    #: to the ground that Chipmunk solves after the contacts in each iteration. The spin friction keeps all
    #: its passes before the solve: as a joint solved after the contacts it would cancel the contacts'
    #: friction spin, which JBox2D's contacts have the last word on (walls no longer square robots, and
    #: carriers facing east stop delivering; measured). neatm, world=report: False (unused).
    friction_between_contacts: bool = False
    #: With ``kick_before_solve``: whether the contacts' restitution sees the ground friction's change.
    #: False: it goes in with the drive's, as velocity. True: only the drive's kick does; the friction's
    #: goes in as a force, which Chipmunk adds after it has set its contacts' bounce and before it solves,
    #: as JBox2D sets each contact's restitution target from the velocities after the forces and before
    #: its iterations, where the friction joints act (measured in the original, PushTrace: a robot
    #: kicked to 0.707 m/s into a medium box leaves it separating at exactly 0.707 m/s, box 0.226, robot
    #: -0.481, though both bodies' friction acted). neatm, world=report: False (unused).
    bounce_before_friction: bool = False
    #: With ``kick_keeps_positions``: where contact overlap is corrected. False: by Chipmunk, which pushes
    #: out a share of the overlap it found *before* its solve (``collision_bias``), as a bias velocity
    #: added to the next move, on top of the solved velocities. True: as Box2D's position solver does it
    #: (b2ContactSolver.solvePositionConstraints, JBox2D's Settings: 3 iterations, baumgarte 0.2,
    #: linearSlop 0.005, maxLinearCorrection 0.2, read from the original's fork): after each pymunk step the
    #: contacts touching where the bodies now are (where Box2D's step began; circles for robots, boxes with
    #: ``polygon_skin`` for resources, the walls as edges with the same skin) are corrected where the
    #: bodies' velocities (and bias) will move them, per contact point by clamp(0.2 (separation + 0.005),
    #: -0.2, 0), positions and angles only, never velocities (``sim.positions``; after a control step's
    #: last physics step only: the original takes one per control step); pair with
    #: ``collision_bias`` 1.0, so that Chipmunk's own correction does not act as well. The original: its
    #: bodies move with exactly the solved velocities (PushTrace: a robot bouncing off a box opens the gap by
    #: its velocity x dt to 0.1 mm) and a resting overlap deeper than the slop is pushed out by 20 % a step.
    #: neatm, world=report: False (unused).
    box2d_positions: bool = False
    #: With ``box2d_positions`` and ``friction_between_contacts``: which bodies the ground pivot may stop.
    #: False: any body whose friction passes alone (no contact) would bring it to rest within the step gets
    #: a pivot limit that stops it. True: only a body touching nothing where the step begins (the contacts
    #: of the position pass): JBox2D re-tests its friction's static state in each velocity iteration on
    #: the velocity the contacts leave, so a box a robot keeps pushing does not come to rest in the step
    #: (MASON seed 3, step 6 of a medium push: box / robot 0.4051 / -0.3739 in the original and in a 1-D
    #: replay of JBox2D's iterations; the pivot that stops the box left it 0.3507 / -0.4283, 0.2 N s of
    #: momentum short). neatm, world=report: False (unused).
    rest_only_untouched: bool = False
    #: With ``friction_per_iteration``: a welded robot's spin friction. False: on the robot's own spin
    #: after the drive (the wheels' couple on the robot alone: 3.6 rad/s in a step at commands (1, 0),
    #: which its kinetic 0.41 N m removes whole, so a carrier hardly turns). True: as JBox2D's passes meet
    #: it, on the spin the weld shares with the resource: in each pass the torque that would stop the robot
    #: alone, within its limit, turns the pair (about 11 times the robot's inertia with a small box), so
    #: most of the couple's turn survives (measured in the original: an east carrier on the forward branch
    #: turns to -0.15 / -0.29 / -0.55 rad at steps 25 / 50 / 100; neatm without it -0.08 / -0.15 / -0.30,
    #: CarrierTrace); with it -0.30 / -0.58 / -1.01, twice as fast, and carriers deliver early (median steps
    #: 216 / 256 east / west against 391 / 397; 14 of 41 calibration figures missed: benchmarks/original/
    #: README.md). neatm, world=report: False (unused).
    weld_spin_friction: bool = False
    #: Box2D's polygon skin, m: resources' boxes and the walls collide as their shapes grown by this much
    #: (rounded corners; the cores, which the sensors and the pickup test read, are unchanged). Box2D
    #: gives every polygon and edge a radius of 2 x linearSlop (0.01 m, ``Settings.polygonRadius``), and
    #: makes a contact point wherever two shapes' cores are closer than their radii' sum, at the start of
    #: the step, whose velocity constraint then blocks approach (with restitution) though the cores have
    #: not met; the position solver leaves them ``collision_slop`` into it. So in JBox2D a robot closing on
    #: a box is stopped or bounced from up to 1 cm away, and rests about 0.5 cm off its face. 0 (neatm,
    #: world=report): shapes collide where they touch, as pymunk's do. 0.01: the original's (measured,
    #: issue 19: benchmarks/original/README.md).
    polygon_skin: float = ranged(0.0, **NON_NEGATIVE)
    #: How much of a contact's overlap pymunk pushes out per second, as ``Space.collision_bias``: the share
    #: of it left after one second. None (neatm, world=report): pymunk's default, 0.9 ** 60 (0.0018;
    #: at 10 Hz 47 % of the overlap found before the solve is pushed out in the next step, on top of the
    #: velocities the solve leaves). Box2D corrects only what still overlaps after its bodies have moved
    #: with the solved velocities (its position solver runs after the move): a robot bouncing off a box it
    #: sank into moves back by exactly its velocities (PushTrace: the gap grows by the relative velocity x
    #: dt to 0.1 mm), where pymunk's correction adds up to 5 cm more after a deep impact, so the robot meets
    #: the box later. 1.0: no correction (overlap is left to the velocities, nearest Box2D's for bouncing
    #: bodies; resting overlaps stay but do not grow). 0.107: 20 % a step at 10 Hz, Box2D's baumgarte for an
    #: overlap that stays (the contact switches' setting, benchmarks/original/README.md).
    collision_bias: Optional[float] = ranged(None, low=0.0, high=1.0)  # noqa: UP045
    #: Contact friction of each material; a pair's coefficient is sqrt(a b) (Box2D's rule). Report: silent.
    #: neatm: 0.5 for every pair. Original: robot 0.7, resource 0.3, wall 0.8 (facts sheet (a)).
    robot_friction: float = ranged(0.5, **NON_NEGATIVE)
    resource_friction: float = ranged(0.5, **NON_NEGATIVE)
    wall_friction: float = ranged(0.5, **NON_NEGATIVE)
    #: Restitution of each material; a pair's is max(a, b) (Box2D's rule), at every impact speed (the
    #: original set Box2D's velocity threshold to 1e-6; pymunk has none). neatm: 0 (inelastic). Original:
    #: robot 1.0, resource 0.4, wall 1.0, so robots bounce off everything (facts sheet (a)).
    robot_restitution: float = ranged(0.0, **SHARE)
    resource_restitution: float = ranged(0.0, **SHARE)
    wall_restitution: float = ranged(0.0, **SHARE)
    #: Linear and angular damping of every dynamic body, per second: v /= 1 + damping dt each physics
    #: step (Box2D's rule; pymunk has one value for both, as the original used 0.1 for both). neatm: 0.
    #: Report: silent. Original: 0.1 (facts sheet (a)).
    damping: float = ranged(0.0, **NON_NEGATIVE)
    #: Largest rotation of a body in one physics step, rad; None: no cap (pymunk). JBox2D caps it at
    #: pi/2 (15.7 rad/s at 0.1 s steps), which bounds the original's spin (facts sheet (a), Turning).
    #: neatm applies it to the velocity between control steps.
    max_rotation: Optional[float] = ranged(None, **POSITIVE)  # noqa: UP045
    # Section 4.1.6: control (sensing and acting) at 10 Hz; physics faster. neatm: 60 Hz physics, read
    # from the report's "velocities 60 times a second". Original: ONE 0.1 s JBox2D step per control step
    # with 6 velocity and 3 position iterations; the report's 60/30 per second is iterations x 10 Hz
    # (facts sheet (a), Time step). pymunk has one iteration count and no position iterations.
    # world=report: 30 Hz with 5 iterations, the cheapest setting whose calibration suite passes (one
    # 0.1 s step breaks table 2's rule for the large resource in pymunk; 30 Hz keeps it; half the physics).
    control_hz: float = ranged(10.0, **POSITIVE)
    physics_hz: float = ranged(60.0, **POSITIVE)
    #: Chipmunk solver iterations (pymunk's default); the 1-2-3 rule holds at 5, 10 and 20.
    solver_iterations: int = ranged(10, low=1, integer=True)
    #: Allowed contact overlap, metres (pymunk's default 0.1 is meant for pixels; Box2D's is 0.005).
    collision_slop: float = ranged(0.005, **POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self, "physics")
        ratio = self.physics_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"physics.physics_hz ({self.physics_hz}) must be a whole multiple of physics.control_hz "
                f"({self.control_hz})"
            )
        # The solver-order switches build on one another (docs/worlds.md).
        for name, needs in (
            ("kick_before_solve", "friction_before_solve"),
            ("friction_per_iteration", "friction_before_solve"),
            ("friction_between_contacts", "friction_per_iteration"),
            ("bounce_before_friction", "kick_before_solve"),
            ("kick_keeps_positions", "kick_before_solve"),
            ("box2d_positions", "kick_keeps_positions"),
            ("rest_only_untouched", "box2d_positions"),
            ("rest_only_untouched", "friction_between_contacts"),
            ("weld_spin_friction", "friction_per_iteration"),
        ):
            if getattr(self, name) and not getattr(self, needs):
                raise ValueError(f"physics.{name} needs physics.{needs}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return round(self.physics_hz / self.control_hz)


@dataclass
class DriveConfig:
    """How wheel commands move a robot, and when it acts (facts sheet (a)); read by ``drive.drive_step``."""

    #: How wheel commands move a robot. ``kinematic`` (neatm, the report's reading: 0.5 m/s per wheel at
    #: command 1, reached at once): a control body moves along the wheel arc and pulls the robot with at
    #: most the wheels' force and torque. ``force`` (the original): each wheel pushes along the heading
    #: with command x torque(v) / wheel radius at ``axle_length / 2`` to the side; the torque is
    #: ``motor_torque`` below ``ramp_start`` and falls to 0 at ``max_speed``; the robot's ground friction
    #: (``robot_friction_*``) and the ``forward_damping`` impulse resist it (facts sheet (a), Drive model).
    model: Drive = Drive.kinematic
    #: Force drive: the torque ramp starts at this speed, m/s (original 0.2; it ends at ``max_speed``).
    ramp_start: float = ranged(0.2, **NON_NEGATIVE)
    #: Force drive: which speed the torque ramp reads. False: the speed along the heading (the intent).
    #: True: the original's bug, the world-frame x velocity, and only when its sign equals the wheel
    #: command's; so a robot facing east is limited and one facing west is not (facts sheet (a)).
    ramp_world_x: bool = False
    #: Force drive: each control step the robot gets an impulse of this fraction of min(m v_fwd, cap)
    #: against its velocity along the heading (the original's misdirected "lateral friction", 0.8 with a
    #: 1.0 N s cap, removes about 80 % of the forward speed) and its spin is cut by ``spin_cut`` (0.08).
    #: 0 / 0: none (facts sheet (a), "Lateral friction" hack).
    forward_damping: float = ranged(0.0, **SHARE)
    forward_damping_cap: float = ranged(1.0, **POSITIVE)
    spin_cut: float = ranged(0.0, low=0.0, high=1.0, high_open=True)
    #: MASON's shuffled update order: each step every robot acts before or after the physics step at
    #: random (p 1/2), so a physics step gets 0, 1 or 2 of its actions (forces add up; a kinematic
    #: robot keeps its last command when it gets none). Drawn per world and step from the world's seed.
    #: False: every robot acts once per step, before the physics (neatm; facts sheet (a), Update order).
    shuffled_order: bool = False

    def __post_init__(self) -> None:
        check_fields(self, "drive")


@dataclass
class PlacementConfig:
    """Where a world's bodies start (facts sheet (a), Placement); read by ``physics.place``."""

    #: ``circles`` (neatm): resources (large first) then robots, bounding circles ``placement_gap`` apart,
    #: centres outside the target area. ``boxes`` (the original): robots, then resources small to large,
    #: axis-aligned bounding boxes padded by ``placement_gap`` that may not overlap each other nor the
    #: target area's box (facts sheet (a), Placement).
    rule: Placement = Placement.circles
    #: Gap between placed objects, m: neatm 0.05; the original pads each box by 0.03.
    placement_gap: float = ranged(0.05, **POSITIVE)
    #: Boxes only: the original keeps a resource's centre one whole rotated-box width (not half) from
    #: the walls, e.g. 1.16 m for a large box at 45 degrees (a quirk; facts sheet (a), Placement).
    placement_wall_quirk: bool = False

    def __post_init__(self) -> None:
        check_fields(self, "placement")


@dataclass
class SensorsConfig:
    """The sensor models (section 4.1.4, table 4; facts sheet (c)); read by ``sensors``."""

    # presets conf/world/report.yaml and conf/world/original.yaml set the original's.
    #: IR range, m. The report quotes 30 cm as the TCRT5000's upper bound (today's default). The original used
    #: 0.2 m (its curve reads ~0 beyond 2 cm anyway); both presets: 0.2. Facts sheet (c), "IR proximity".
    ir_range: float = ranged(0.30, **POSITIVE)
    #: IR field of view, rad. Not in the report: today 60 degrees. The original's 0.2 rad (11.5 degrees, "a
    #: guess" in its code) is not a bug: both presets use it. Facts sheet (c), "IR proximity".
    ir_fov: float = ranged(math.radians(60.0), low=0.0, high=math.pi, low_open=True)
    #: IR response to the nearest distance d (metres). ``linear`` (today): 1 - d / ir_range. ``gamma`` (the
    #: original, both presets): min(6.64 x Gamma(shape 2.5, scale 2) pdf at d in mm, 1): 0 at contact, 0.54 at
    #: 1 mm, 1.0 at 3 mm, 0.19 at 10 mm, ~0 beyond 15 mm. Facts sheet (c), "IR proximity".
    ir_response: Response = Response.linear
    #: Ultrasonic range, m: 4 m in the report (Khepera III manual), today and the original.
    ultrasonic_range: float = ranged(4.0, **POSITIVE)
    #: Ultrasonic field of view, rad. Not in the report: today 55 degrees; the original 1.22 rad (70 degrees),
    #: used by both presets. Facts sheet (c), "Ultrasonic".
    ultrasonic_fov: float = ranged(math.radians(55.0), low=0.0, high=math.pi, low_open=True)
    #: Below this distance the ultrasonic sensor sees an object but not its distance (section 4.1.4: 20 cm).
    ultrasonic_blind: float = ranged(0.20, **NON_NEGATIVE)
    #: Ultrasonic response. ``linear`` (today): 1 - max(d, blind) / range, 0.95 inside the blind distance.
    #: ``span`` (the original, both presets): 1.0 inside it, 1 - (d - blind) / (range - blind) beyond. Facts
    #: sheet (c), "Ultrasonic".
    ultrasonic_response: Response = Response.linear
    #: Shape of every positioned sensor's field. ``cone`` (today; the original's code from 2014-12-06, after
    #: the report; the report preset): a sector of radius range. ``triangle`` (the original at the report's
    #: commit): apex on the rim at the bearing, axis at bearing + orientation, far corners at range x (cos,
    #: +-sin)(fov / 2), so its reach along the axis is range x cos(fov / 2) (3.28 m for the ultrasonic). Which
    #: objects are in the field follows this shape under either reading rule. Facts sheet (c), "Field
    #: geometry".
    sensor_field: FieldShape = FieldShape.cone
    #: How a resource (square) in the field is measured. ``exact`` (today, report preset): its nearest point
    #: in the field. ``original``: three rays from the apex, the axis (length range) and, only if that misses,
    #: the left then the right edge (to range x (1, +-tan(fov / 2)) in the sensor's frame); the distance is
    #: the hit fraction x range, so an edge hit reads cos(fov / 2) nearer than it is (0.82 x for the
    #: ultrasonic); a square in the field that no ray hits is not seen, unless the apex is inside it. Facts
    #: sheet (c), "Distance computation".
    resource_sensing: Sensing = Sensing.exact
    #: How another robot (circle) in the field is measured. ``exact``: its nearest point in the field.
    #: ``original``: |centre| - r when the centre is between the edge lines; otherwise the point where the
    #: edge line it crosses leaves the circle (the far one of the two crossings), which overstates the
    #: distance by up to the chord. A circle counts as "between" by a vertical test at the centre's axial
    #: distance. Facts sheet (c), "Distance computation".
    robot_sensing: Sensing = Sensing.exact
    #: How a wall in the field is measured. ``exact``: its nearest point in the field. ``original``: the
    #: original's line arithmetic: a wall square to the axis (or along it) gives the distance to its nearest
    #: point in the wedge; any other wall gives the distance to the wall's point at lateral offset +-tan(fov /
    #: 2) metres in the sensor's frame (or a wall end), picked by a perpendicular-foot test that mixes the
    #: sensor's world position into its own frame, so it can read metres off (e.g. 0.82 m for a wall 0.35 m
    #: ahead at a 0.1 rad slant, a negative ultrasonic reading beyond 4 m). Facts sheet (c), "Distance
    #: computation" ("walls have their own line maths"; AgentSensor.senseEdgeFixture at the report's commit).
    wall_sensing: Sensing = Sensing.exact
    #: What decides which objects are in a field. False (today, report preset): the current poses. True
    #: (the original): the poses one control step earlier, while distances use the current ones. JBox2D
    #: finds a sensor's fixtures at the start of a physics step and the robot reads them after it, so with
    #: the original's single 0.1 s physics step per control step what a sensor sees lags by one step: an
    #: object entering the field is missed for a step, one leaving is measured (by the reading rule, at its
    #: current place) for one more, and a robot spinning at up to pi/2 per step reads only what was in its
    #: field before the turn. Not in the facts sheet (JBox2D's World.step: contacts are updated before the
    #: solver moves the bodies); a world's first observation uses the current poses.
    stale_contacts: bool = False
    #: How the original's wall rule (``wall_sensing`` = ``original``; no effect otherwise) does its sums.
    #: False (the report's reading, the report preset): in float64 from the robot's float64 pose. True (the
    #: original as it ran): as AgentSensor does them in JBox2D's objects, in float32, with every rotation
    #: (the body's, the sensor's on the body, the wall's) rounded through JBox2D's sine table (the fork's
    #: SINCOS_LUT_ENABLED: no interpolation, 1.1e-4 rad steps; ``sim.sensors.jbox2d_sincos``), a wall in a
    #: triangle when within the shapes' 2 cm of skins, and the ``span`` curve in float32 (for every object).
    #: A field whose axis runs within 1e-3 rad of a wall reads differently: a heading within 5.5e-5 rad of
    #: an axis is taken as on it, a negative angle's rotation lands 2.5e-5 rad off its positive twin, and
    #: the line arithmetic amplifies that near parallel; measured, all 6000 readings of UltrasonicWalls
    #: match float32-exactly (benchmarks/original/README.md, "Rotations"). Robots and resources are still
    #: measured in float64.
    jbox2d_rotation: bool = False
    #: Bottom sensor: how far ahead of the robot's centre it looks at the floor, m. Today 0 (the centre); the
    #: original (both presets) 0.95 r = 0.1425 m. Facts sheet (c), "Bottom sensor".
    bottom_offset: float = ranged(0.0, **NON_NEGATIVE)
    #: Bottom sensor response. ``step`` (today): 1 if its point is over the target area, else 0. ``gamma``
    #: (the original, both presets): the IR's Gamma curve at (distance from its point to the area +
    #: bottom_height), 1.0 over the area, 0.43 at 5 mm and 0.08 at 10 mm outside, 0 beyond bottom_radius.
    #: Facts sheet (c).
    bottom_response: BottomResponse = BottomResponse.step
    #: ``gamma`` only: radius of the bottom sensor's circular field, m (0.05 in the original): no reading
    #: beyond.
    bottom_radius: float = ranged(0.05, **POSITIVE)
    #: ``gamma`` only: the sensor's height above the floor, m (0.0025 in the original: the curve peaks over
    #: the area).
    bottom_height: float = ranged(0.0025, **NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self, "sensors")
        # ``span`` divides by range - blind.
        span = self.ultrasonic_response is Response.span
        check_number(
            "sensors.ultrasonic_blind", self.ultrasonic_blind, high=self.ultrasonic_range, high_open=span
        )
        originals = (self.resource_sensing, self.robot_sensing, self.wall_sensing)
        if self.sensor_field is FieldShape.triangle or Sensing.original in originals:  # tan(fov / 2) finite
            check_number("sensors.ir_fov", self.ir_fov, high=math.pi, high_open=True)
            check_number("sensors.ultrasonic_fov", self.ultrasonic_fov, high=math.pi, high_open=True)


@dataclass
class PickupConfig:
    """Section 4.1.5's pickup heuristic (facts sheet (b)); read by ``pickup.pickups`` and the drive phase."""

    #: Section 4.1.5's guidance heuristic on or off (off: robots only push, e.g. for calibration).
    guidance: bool = True
    # Section 4.1.5: the pickup field, 10 x 20 cm just in front of the robot (neatm reads it as 10 cm
    # deep and 20 cm wide; so does the original).
    pickup_depth: float = ranged(0.10, **POSITIVE)
    pickup_width: float = ranged(0.20, **POSITIVE)
    #: Where the pickup field is. True: just ahead of the rim (the report; the original's intent and its
    #: drawing). False: centred on the robot's centre, wholly inside its body, the original's bug (its
    #: sensor ignored its offset), so a pickup fires only when a resource penetrates the robot by about
    #: 3 cm (field corners) to 9 cm (front; facts sheet (b), Pickup field).
    pickup_in_front: bool = True
    #: Tolerance of the overlap test, m: JBox2D's polygon skins (0.01 m on the field and on the resource)
    #: make the original's field touch a resource 0.02 m away (the facts sheet's reading). neatm and the
    #: report: 0 (exact). world=original: 0.005, measured: with 0.02 a robot driving into a box face is
    #: bound at its first impacts (39 of 40 probes, steps 8-114), where the original bounces off for up to
    #: 200 steps first (32 of 40, median step 162-167), and a wandering team picks up 11.7 / 11.9 times
    #: per exp2 / exp3 episode against 7.2 / 8.7; with 0.005, 31 of 40 (median 146 west, 145.5 north)
    #: and 7.5 / 7.6 (0: 29 of 40, 5.3 / 5.9). pymunk's positions after a step still hold the impact's
    #: overlap, which JBox2D's position iterations have partly removed when its sensor's contacts are
    #: next updated.
    pickup_skin: float = ranged(0.0, **NON_NEGATIVE)
    #: "Properly aligned" (4.1.5) is not defined: the heading must be within this angle of a face normal.
    #: pi/4 means any heading: the original has no alignment condition (facts sheet (b)).
    pickup_alignment: float = ranged(math.radians(20.0), low=0.0, high=math.pi / 4, low_open=True)
    #: Attachment cap per resource size: the original's ``pushingBots`` anchor slots per side (1, 2, 3 for
    #: small, medium, large, table 2's robots needed); a pickup is refused once that many robots hold the
    #: resource. 0: no cap (neatm). Facts sheet (a), pushingBots.
    small_slots: int = ranged(0, low=0, integer=True)
    medium_slots: int = ranged(0, low=0, integer=True)
    large_slots: int = ranged(0, low=0, integer=True)
    #: The first robot to attach fixes the resource's "sticky" side (the side nearest its centre); later
    #: robots attach only on that side, at the nearest free slot (evenly spaced along it), and only with
    #: their centre within ``anchor_reach`` of it. Reset when the resource is collected. False: any face,
    #: no slots (neatm). Needs the slots. Original: True, reach 2.5 r = 0.375 m (facts sheet (b)).
    sticky_side: bool = False
    anchor_reach: float = ranged(0.375, **POSITIVE)
    #: The pickup joint. ``tow_bar`` (neatm): a pin between the centres at their current distance, no
    #: torque, the pair does not collide. ``weld`` (the original): the robot is snapped square to the
    #: face with its front point (r + 0.01 m) at its slot (the face's middle without slots) and welded
    #: there; the pair still collides (facts sheet (b), Joint).
    joint: Joint = Joint.tow_bar
    #: The weld as JBox2D's solver leaves it. JBox2D solves joints before contacts in each velocity
    #: iteration, and a welded robot's rim, 1 cm off the face, touches it through Box2D's 1 cm polygon
    #: skin; so the contact has the last word: each step the pair leaves the solver separating along the
    #: robot's heading at restitution (1.0 for robot on resource) x the robot's approach on the face as
    #: the step starts (measured: 0.176 m/s for a small resource; benchmarks/original/README.md), the
    #: position solver keeps the weld's distance, and the robot's next readings (the torque ramp, the
    #: forward-damping impulse, 80 % of its momentum) see it that much slower than the resource. pymunk
    #: (contacts first, then joints; no skin) leaves the pair moving together. True (world=original): a
    #: welded robot's drive reads its velocity less its share of that separation (the pair's mass but its
    #: own over the pair's), so less of the pair's momentum is damped away (force drive and weld only).
    #: False (neatm, world=report): the pymunk pair's common velocity.
    weld_bounce: bool = False
    #: Strength of the pickup joint, N; None: unbreakable (the original's weld). neatm's tow bar: 200 N,
    #: far above what 20 robots can pull apart.
    pickup_max_force: Optional[float] = ranged(200.0, **POSITIVE)  # noqa: UP045
    #: How a robot holding a resource steers toward the target area (the south wall, compass -pi/2).
    #: ``turn_to_target`` (neatm): turn in place (gain ``guidance_gain``), drive forward once facing it.
    #: ``quadrant`` (the original): its four-quadrant rule, e.g. target ahead-left: right wheel 1, left
    #: 1 - a/(pi/2); target behind: both wheels backwards. With the force drive and a weld such a robot
    #: cannot turn: |left - right| <= 1 is below the 1.47 needed to turn (facts sheet (b), Steering).
    steering: Steering = Steering.turn_to_target
    #: Heading-error gain of ``turn_to_target`` (wheel command per radian). Not in the report.
    guidance_gain: float = ranged(2.0, **POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self, "pickup")
        if self.sticky_side and 0 in self.slots():
            raise ValueError("pickup.sticky_side needs slots: small_slots, medium_slots and large_slots >= 1")

    def slots(self) -> tuple[int, int, int]:
        """Attachment cap per size (small, medium, large); 0 is no cap."""
        return (self.small_slots, self.medium_slots, self.large_slots)


#: The parts of a SimConfig, by name (its fields and the nodes of ``sim`` in conf/).
PARTS = {
    "arena": ArenaConfig,
    "physics": PhysicsConfig,
    "drive": DriveConfig,
    "placement": PlacementConfig,
    "sensors": SensorsConfig,
    "pickup": PickupConfig,
}
#: Fields of the flat shape renamed in their part (the rest keep their names): old name -> (part, name).
RENAMED = {"drive": ("drive", "model"), "placement": ("placement", "rule")}


@dataclass
class SimConfig:
    """The world: physics, robots and sensors, in parts. SI units: metres, kilograms, seconds, radians."""

    arena: ArenaConfig = field(default_factory=ArenaConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    drive: DriveConfig = field(default_factory=DriveConfig)
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    pickup: PickupConfig = field(default_factory=PickupConfig)

    def __post_init__(self) -> None:
        # What ties two parts together.
        check_number("drive.ramp_start", self.drive.ramp_start, high=self.arena.max_speed)
        check_number("sensors.bottom_offset", self.sensors.bottom_offset, high=self.arena.robot_radius)
        if self.physics.friction_before_solve and self.drive.model is not Drive.force:
            raise ValueError("physics.friction_before_solve needs the force drive (drive.model: force)")

    @property
    def draws_during_episode(self) -> bool:
        """Whether a world draws from its seed after placing its bodies (MASON's shuffled update order,
        ``drive.shuffled_order``). If not, two worlds placed alike with the same robots run one episode,
        bit for bit."""
        return self.drive.shuffled_order

    def replace(self, **changes: dict) -> SimConfig:
        """A copy with fields of some parts changed, e.g. ``sim.replace(drive={"shuffled_order": True})``."""
        unknown = set(changes) - set(PARTS)
        if unknown:
            raise ValueError(f"{sorted(unknown)}: a SimConfig's parts are {list(PARTS)}")
        return replace(
            self, **{name: replace(getattr(self, name), **values) for name, values in changes.items()}
        )


def migrate_flat(sim: dict) -> dict:
    """A stored SimConfig of the flat shape (neatm before its parts, e.g. a checkpoint's ``sim``) in
    parts; one already in parts is returned as it is."""
    if all(isinstance(v, dict) for v in sim.values()) and set(sim) <= set(PARTS):
        return sim
    where = {f: (part, f) for part, cls in PARTS.items() for f in cls.__dataclass_fields__} | RENAMED
    unknown = sorted(set(sim) - set(where))
    if unknown:
        raise ValueError(f"sim: unknown fields {unknown} (a SimConfig's parts are {list(PARTS)})")
    nested: dict[str, dict] = {}
    for old, value in sim.items():
        part, name = where[old]
        nested.setdefault(part, {})[name] = value
    return nested


@dataclass
class TaskConfig:
    """What the robots must do: the resource mix (table 5), the episode length and the fitness."""

    name: str = "exp2"
    # Table 5 (experiment 2 by default): how many small, medium and large resources.
    n_small: int = 5
    n_medium: int = 5
    n_large: int = 5
    # Section 4.2.1: 20 robots in every experiment.
    n_robots: int = 20
    # Table 12: 10,000 control steps at most.
    max_steps: int = 10_000
    # Equation 5: values of the three sizes and the two weights of the fitness.
    small_value: float = 1.0
    medium_value: float = 2.0
    large_value: float = 3.0
    value_weight: float = 100.0
    time_weight: float = 20.0

    def __post_init__(self) -> None:
        for name in ("n_small", "n_medium", "n_large"):
            check_number(name, getattr(self, name), low=0, integer=True)
        for name in ("n_robots", "max_steps"):
            check_number(name, getattr(self, name), low=1, integer=True)
        if self.n_resources < 1:
            raise ValueError("a task needs at least one resource (n_small + n_medium + n_large >= 1)")
        for name in ("small_value", "medium_value", "large_value"):
            check_number(name, getattr(self, name), **POSITIVE)
        for name in ("value_weight", "time_weight"):
            check_number(name, getattr(self, name), low=0.0)

    @property
    def n_resources(self) -> int:
        return self.n_small + self.n_medium + self.n_large

    def resource_sizes(self) -> list[int]:
        """Size index (0 small, 1 medium, 2 large) of each resource, in world order (large first)."""
        return [2] * self.n_large + [1] * self.n_medium + [0] * self.n_small

    def values(self) -> tuple[float, float, float]:
        return (self.small_value, self.medium_value, self.large_value)

    def fitness(self, value_collected: float, value_total: float, steps: int) -> float:
        """Equation 5: f = 100 v_c / v_t + 20 (1 - s_e / s_t)."""
        return self.value_weight * value_collected / value_total + self.time_weight * (
            1.0 - steps / self.max_steps
        )


#: Table 5: (small, medium, large) resources of the report's three experiments.
EXPERIMENTS = {"exp1": (15, 0, 0), "exp2": (5, 5, 5), "exp3": (0, 5, 10)}


def task_for(name: str, **overrides) -> TaskConfig:
    """The TaskConfig of one of the report's experiments (``exp1``, ``exp2``, ``exp3``; table 5)."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: use one of {sorted(EXPERIMENTS)}")
    small, medium, large = EXPERIMENTS[name]
    return TaskConfig(name=name, n_small=small, n_medium=medium, n_large=large, **overrides)
