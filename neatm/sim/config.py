"""Configuration of the foraging world: the physics and robots (`SimConfig`) and the task (`TaskConfig`).

Defaults are the report's values with the table cited; where the report is silent the default is
documented here (see also ``shared/reference/simulation-notes.md`` for where those figures come from).
Both are OmegaConf-compatible structured configs: plain scalar fields, range checks in ``__post_init__``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from neatm.checks import check_number


# Enum members are lower-case: OmegaConf reads enums by name, so YAML says `triangle`.
class Response(StrEnum):
    """A positioned sensor's reading of the nearest distance d (see SimConfig.ir_response)."""

    linear = "linear"  # 1 - max(d, blind) / range
    span = "span"  # 1 at or inside the blind distance, else 1 - (d - blind) / (range - blind)
    gamma = "gamma"  # min(6.64 x Gamma(2.5, 2) pdf at d in mm, 1)


class FieldShape(StrEnum):
    """A positioned sensor's field (see SimConfig.sensor_field)."""

    cone = "cone"
    triangle = "triangle"


class Sensing(StrEnum):
    """How an object in a field is measured: its exact nearest point, or the original's rule."""

    exact = "exact"
    original = "original"


class BottomResponse(StrEnum):
    """The bottom sensor's reading (see SimConfig.bottom_response)."""

    step = "step"
    gamma = "gamma"


@dataclass
class SimConfig:
    """Physics, robots and sensors. SI units: metres, kilograms, seconds, radians."""

    # Table 1: 20 x 20 m arena, 20 x 4 m target area along one wall (neatm puts it along y = 0).
    arena_size: float = 20.0
    target_depth: float = 4.0

    # Table 3: Khepera-like robots.
    robot_diameter: float = 0.30
    robot_mass: float = 0.7
    wheel_diameter: float = 0.06
    motor_torque: float = 0.075  # N m per wheel
    max_speed: float = 0.5  # m/s
    #: Not in the report: Khepera III proportions scaled to a 30 cm body; gives a 5 rad/s top turn rate.
    axle_length: float = 0.20

    # Table 2: square resources, side (m) and mass (kg) per size; values are the task's (equation 5).
    small_side: float = 0.40
    small_mass: float = 1.0
    medium_side: float = 0.60
    medium_mass: float = 3.0
    large_side: float = 0.80
    large_mass: float = 6.0

    #: Ground (Coulomb) friction force per kg of a resource. Not in the report ("simplified friction",
    #: 4.1.6): 2.0 N/kg is the middle of the band (5 N drive / 3..2 N per kg) where one robot moves a small
    #: resource, two a medium and three a large one (table 2).
    ground_friction: float = 2.0
    #: Contact friction coefficient between two touching shapes (robots, resources, walls). Not in the report.
    contact_friction: float = 0.5

    # Section 4.1.6: control (sensing and acting) at 10 Hz; physics faster. 60 Hz physics is the report's
    # velocity rate; neatm integrates positions at the same rate.
    control_hz: float = 10.0
    physics_hz: float = 60.0
    #: Chipmunk solver iterations (pymunk's default); the 1-2-3 rule holds at 5, 10 and 20.
    solver_iterations: int = 10
    #: Allowed contact overlap, metres (pymunk's default 0.1 is meant for pixels).
    collision_slop: float = 0.005

    # ---- Sensors (section 4.1.4, table 4; facts sheet section (c)). Today's values are the defaults; the
    # presets conf/world/report.yaml and conf/world/original.yaml set the original's.
    #: IR range, m. The report quotes 30 cm as the TCRT5000's upper bound (today's default). The original used
    #: 0.2 m (its curve reads ~0 beyond 2 cm anyway); both presets: 0.2. Facts sheet (c), "IR proximity".
    ir_range: float = 0.30
    #: IR field of view, rad. Not in the report: today 60 degrees. The original's 0.2 rad (11.5 degrees, "a
    #: guess" in its code) is not a bug: both presets use it. Facts sheet (c), "IR proximity".
    ir_fov: float = math.radians(60.0)
    #: IR response to the nearest distance d (metres). ``linear`` (today): 1 - d / ir_range. ``gamma`` (the
    #: original, both presets): min(6.64 x Gamma(shape 2.5, scale 2) pdf at d in mm, 1): 0 at contact, 0.54 at
    #: 1 mm, 1.0 at 3 mm, 0.19 at 10 mm, ~0 beyond 15 mm. Facts sheet (c), "IR proximity".
    ir_response: Response = Response.linear
    #: Ultrasonic range, m: 4 m in the report (Khepera III manual), today and the original.
    ultrasonic_range: float = 4.0
    #: Ultrasonic field of view, rad. Not in the report: today 55 degrees; the original 1.22 rad (70 degrees),
    #: used by both presets. Facts sheet (c), "Ultrasonic".
    ultrasonic_fov: float = math.radians(55.0)
    #: Below this distance the ultrasonic sensor sees an object but not its distance (section 4.1.4: 20 cm).
    ultrasonic_blind: float = 0.20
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
    #: Bottom sensor: how far ahead of the robot's centre it looks at the floor, m. Today 0 (the centre); the
    #: original (both presets) 0.95 r = 0.1425 m. Facts sheet (c), "Bottom sensor".
    bottom_offset: float = 0.0
    #: Bottom sensor response. ``step`` (today): 1 if its point is over the target area, else 0. ``gamma``
    #: (the original, both presets): the IR's Gamma curve at (distance from its point to the area +
    #: bottom_height), 1.0 over the area, 0.43 at 5 mm and 0.08 at 10 mm outside, 0 beyond bottom_radius.
    #: Facts sheet (c).
    bottom_response: BottomResponse = BottomResponse.step
    #: ``gamma`` only: radius of the bottom sensor's circular field, m (0.05 in the original): no reading
    #: beyond.
    bottom_radius: float = 0.05
    #: ``gamma`` only: the sensor's height above the floor, m (0.0025 in the original: the curve peaks over
    #: the area).
    bottom_height: float = 0.0025

    #: Section 4.1.5's guidance heuristic on or off (off: robots only push, e.g. for calibration).
    guidance: bool = True
    # Section 4.1.5: the pickup field, 10 x 20 cm just in front of the robot (neatm reads it as 10 cm
    # deep and 20 cm wide).
    pickup_depth: float = 0.10
    pickup_width: float = 0.20
    #: "Properly aligned" (4.1.5) is not defined: the heading must be within this angle of a face normal.
    pickup_alignment: float = math.radians(20.0)
    #: Strength of the pickup joint, N. Not in the report; far above what 20 robots can pull apart.
    pickup_max_force: float = 200.0
    #: Heading-error gain of the guidance heuristic's steering (wheel command per radian). Not in the report.
    guidance_gain: float = 2.0

    def __post_init__(self) -> None:
        for name, kind in _ENUM_FIELDS.items():
            value = getattr(self, name)
            try:
                setattr(self, name, kind(value))
            except ValueError:
                raise ValueError(f"{name} must be one of {[k.value for k in kind]}, got {value!r}") from None
        for name in (
            "arena_size",
            "robot_diameter",
            "robot_mass",
            "wheel_diameter",
            "motor_torque",
            "max_speed",
            "axle_length",
            "small_side",
            "small_mass",
            "medium_side",
            "medium_mass",
            "large_side",
            "large_mass",
            "ground_friction",
            "control_hz",
            "ir_range",
            "ultrasonic_range",
            "pickup_depth",
            "pickup_width",
            "pickup_max_force",
            "guidance_gain",
            "collision_slop",
        ):
            check_number(name, getattr(self, name), low=0.0, low_open=True)
        check_number("target_depth", self.target_depth, low=0.0, high=self.arena_size / 2, low_open=True)
        check_number("contact_friction", self.contact_friction, low=0.0)
        check_number("physics_hz", self.physics_hz, low=0.0, low_open=True)
        ratio = self.physics_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"physics_hz ({self.physics_hz}) must be a whole multiple of control_hz ({self.control_hz})"
            )
        check_number("solver_iterations", self.solver_iterations, low=1, integer=True)
        # Table 4: field of view in (0, pi].
        check_number("ir_fov", self.ir_fov, low=0.0, high=math.pi, low_open=True)
        check_number("ultrasonic_fov", self.ultrasonic_fov, low=0.0, high=math.pi, low_open=True)
        # ``span`` divides by range - blind.
        span = self.ultrasonic_response is Response.span
        check_number(
            "ultrasonic_blind", self.ultrasonic_blind, low=0.0, high=self.ultrasonic_range, high_open=span
        )
        originals = (self.resource_sensing, self.robot_sensing, self.wall_sensing)
        if self.sensor_field is FieldShape.triangle or Sensing.original in originals:  # tan(fov / 2) finite
            check_number("ir_fov", self.ir_fov, high=math.pi, high_open=True)
            check_number("ultrasonic_fov", self.ultrasonic_fov, high=math.pi, high_open=True)
        check_number("bottom_offset", self.bottom_offset, low=0.0, high=self.robot_radius)
        check_number("bottom_radius", self.bottom_radius, low=0.0, low_open=True)
        check_number("bottom_height", self.bottom_height, low=0.0)
        check_number("pickup_alignment", self.pickup_alignment, low=0.0, high=math.pi / 4, low_open=True)

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return round(self.physics_hz / self.control_hz)

    @property
    def robot_radius(self) -> float:
        return self.robot_diameter / 2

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


_ENUM_FIELDS = {
    "ir_response": Response,
    "ultrasonic_response": Response,
    "sensor_field": FieldShape,
    "resource_sensing": Sensing,
    "robot_sensing": Sensing,
    "wall_sensing": Sensing,
    "bottom_response": BottomResponse,
}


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
            check_number(name, getattr(self, name), low=0.0, low_open=True)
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
