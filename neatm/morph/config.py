"""MorphConfig: the NEAT-M parameters of the report's tables 9-11, plus neatm's documented defaults.

The NEAT parameters (table 6, the weight sub-operators of table 8) stay in ``NEATConfig``; this holds
what NEAT-M adds: the operator mix of table 10 (which replaces table 7's), the sensor position
sub-operators of table 11, the add-sensor settings and the equation-4 constants.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Optional

from neatm.checks import check_number
from neatm.neat.config import WeightMutationSpec, WeightMutator
from neatm.sim.morphology import SensorType


class MutationKind(StrEnum):
    """Perturb a value by Gaussian noise, or reset it to a uniformly random one (tables 8 and 11)."""

    # lower-case member names: OmegaConf reads enums by name, so YAML says `perturb` (as NEATConfig's)
    perturb = "perturb"
    reset = "reset"


@dataclass
class PositionMutation:
    """One row of table 11: how many sensors are chosen and what is done to their positions."""

    probability: float
    kind: MutationKind = MutationKind.perturb
    n_sensors: int = 1
    #: Gaussian standard deviations (radians) of a perturbation; unused by a reset.
    sigma_bearing: float = 0.0
    sigma_orientation: float = 0.0

    def __post_init__(self) -> None:
        self.kind = MutationKind(self.kind)
        check_number("position_mutations.probability", self.probability, low=0)
        if self.n_sensors not in (1, 2):
            raise ValueError(f"position_mutations.n_sensors must be 1 or 2 (table 11), got {self.n_sensors}")
        for name in ("sigma_bearing", "sigma_orientation"):
            check_number(f"position_mutations.{name}", getattr(self, name), low=0)
        if self.kind == MutationKind.perturb and self.sigma_bearing == 0 and self.sigma_orientation == 0:
            raise ValueError(
                "position_mutations: a perturbation needs sigma_bearing or sigma_orientation > 0"
            )


@dataclass
class OperatorProbabilities:
    """Table 10: the probability of each NEAT-M operator producing an offspring (normalised on use)."""

    crossover: float = 0.40
    link_weight: float = 0.465
    add_node: float = 0.01
    add_link: float = 0.01
    remove_link: float = 0.005
    sensor_position: float = 0.10
    add_sensor: float = 0.01

    def __post_init__(self) -> None:
        values = self.as_dict()
        for name, p in values.items():
            check_number(f"operators.{name}", p, low=0)
        if sum(values.values()) <= 0:
            raise ValueError("operators: at least one operator probability must be > 0")

    def as_dict(self) -> dict[str, float]:
        return {
            "crossover": self.crossover,
            "link_weight": self.link_weight,
            "add_node": self.add_node,
            "add_link": self.add_link,
            "remove_link": self.remove_link,
            "sensor_position": self.sensor_position,
            "add_sensor": self.add_sensor,
        }


def _table_11() -> list[PositionMutation]:
    perturb, reset = MutationKind.perturb, MutationKind.reset
    return [
        PositionMutation(0.225, perturb, 1, sigma_bearing=0.005, sigma_orientation=0.01),
        PositionMutation(0.225, perturb, 2, sigma_bearing=0.005, sigma_orientation=0.01),
        PositionMutation(0.225, perturb, 1, sigma_bearing=0.1, sigma_orientation=0.05),
        PositionMutation(0.225, perturb, 2, sigma_bearing=0.1, sigma_orientation=0.05),
        PositionMutation(0.05, reset, 1),
        PositionMutation(0.05, reset, 2),
    ]


def _new_sensor_weights() -> dict[str, list[WeightMutationSpec]]:
    # The report gives no values, only the direction (s. 3.2.2): large weights for the short-range, narrow
    # IR sensor (otherwise it would barely matter when it does fire), conservative ones for the wide,
    # long-range ultrasonic. neatm's documented choice reuses table 8's mutators on every new link
    # (proportion 1): IR links are reset (uniform in the weight range), ultrasonic links get table 8's
    # larger perturbation (sigma 0.2) away from 0.
    every_link = {"links": 0, "proportion": 1.0}
    return {
        SensorType.IR.value: [WeightMutationSpec(1.0, WeightMutator.reset, **every_link)],
        SensorType.ULTRASONIC.value: [WeightMutationSpec(1.0, WeightMutator.perturb, 0.2, **every_link)],
    }


@dataclass
class MorphConfig:
    #: The morphology every initial genome carries: a name (``minimal``, ``khepera``) or a JSON file. The
    #: report says only "identical and minimal" (s. 3.1.1); ``minimal`` is the bottom sensor plus one IR and
    #: one ultrasonic sensor facing forward (documented choice, see ``neatm.sim.morphology.MINIMAL``).
    start_morphology: str = "minimal"
    #: Table 10.
    operators: OperatorProbabilities = field(default_factory=OperatorProbabilities)
    #: Table 11: chosen with these probabilities when a sensor position mutation is performed.
    position_mutations: list[PositionMutation] = field(default_factory=_table_11)
    #: Type of a new sensor (s. 4.2.3: IR 60 %, ultrasonic 40 %), keyed by ``SensorType`` value.
    new_sensor_types: dict[str, float] = field(
        default_factory=lambda: {SensorType.IR.value: 0.6, SensorType.ULTRASONIC.value: 0.4}
    )
    #: Table 9: chance of a link from a new sensor to each output and hidden node.
    new_sensor_connection_density: float = 0.1
    #: Per sensor type, the weight mutation (table-8 sub-operators, one drawn by probability) applied to a
    #: new sensor's links after they start at weight 0 (s. 3.2.2; documented default, see above).
    new_sensor_weights: dict[str, list[WeightMutationSpec]] = field(default_factory=_new_sensor_weights)
    #: s. 4.2.3: at most 10 sensors per robot. Counted as the report counts them (its Khepera morphology,
    #: six positioned sensors plus the bottom one, is "a total of 7 sensors"): the bottom sensor included.
    max_sensors: int = 10
    #: Table 9: equation-4 weights of the mean bearing and orientation differences.
    c4: float = 0.4
    c5: float = 0.1
    # --- the report's runs (``original``) beside the report's text; facts sheet (f) unless noted ---
    #: The start morphology's positioned sensors (the minimal one's IR and ultrasonic) at a uniformly
    #: random bearing and orientation drawn for each initial genome, as the original did ("Start
    #: morphology"); False: every genome starts with the same, ``start_morphology``'s positions (the
    #: report's "identical and minimal").
    random_start_positions: bool = False
    #: Remove link also deletes a positioned sensor whose last link it removed, as the original's NEAT-M
    #: remove link did (facts sheet (e), "Add node / add link / remove link"); False: sensors are never
    #: lost (the report names no such effect). The original could delete the bottom sensor too; neatm
    #: keeps it, since every robot's observation column 0 is the bottom sensor (docs/INTERFACES.md).
    remove_orphaned_sensors: bool = False
    #: Equation 4's bearing difference taken around the circle (in [0, 1] after dividing by pi), so
    #: sensors either side of the back are close; False: the plain difference in [0, 2], as the original
    #: computed it ("Equation 4").
    wrap_bearing_difference: bool = True
    #: Equation 4's means also count the bottom sensor as a matched pair (difference 0), as the original
    #: did ("Equation 4"); False: only positioned sensors are compared (neatm's reading).
    count_bottom_sensor: bool = False
    #: Table 11's small perturbation (its first two rows, sigma_bearing 0.005, sigma_orientation 0.01 as
    #: the report prints them) applied with the two sigmas swapped, as the original's code passed them
    #: (bearing 0.01, orientation 0.005; "Sensor position operator"); False: as the table says.
    swap_small_sigmas: bool = False
    #: The proportion of links NEAT-M's 4th link-weight sub-operator (table 8's perturbation of a
    #: proportion of links with the small sigma, ``NEATConfig.weight_mutations[3]``) selects. None: NEAT's
    #: (0.02, table 8, as the report gives it); the original's NEAT-M had 0.004, a typo (facts sheet (e),
    #: "Table 8 weight sub-operators").
    link_weight_proportion: Optional[float] = None  # noqa: UP045  # OmegaConf reads Optional[...]

    def __post_init__(self) -> None:
        known = {t.value for t in SensorType}
        # Plain dicts (a caller's, or a YAML file's) become the typed entries.
        if isinstance(self.operators, dict):
            self.operators = OperatorProbabilities(**self.operators)
        self.position_mutations = [
            m if isinstance(m, PositionMutation) else PositionMutation(**m) for m in self.position_mutations
        ]
        if not self.start_morphology:
            raise ValueError("start_morphology must name a morphology or a JSON file")
        if not self.position_mutations:
            raise ValueError("position_mutations must list at least one table-11 sub-operator")
        if sum(m.probability for m in self.position_mutations) <= 0:
            raise ValueError("position_mutations: at least one probability must be > 0")
        for name in ("new_sensor_types", "new_sensor_weights"):
            unknown = set(getattr(self, name)) - known
            if unknown:
                raise ValueError(f"{name}: unknown sensor types {sorted(unknown)}; known: {sorted(known)}")
        for t, p in self.new_sensor_types.items():
            check_number(f"new_sensor_types[{t!r}]", p, low=0)
        if sum(self.new_sensor_types.values()) <= 0:
            raise ValueError("new_sensor_types: at least one sensor type needs a probability > 0")
        self.new_sensor_weights = {
            t: [s if isinstance(s, WeightMutationSpec) else WeightMutationSpec(**s) for s in specs]
            for t, specs in self.new_sensor_weights.items()
        }
        for t, p in self.new_sensor_types.items():
            specs = self.new_sensor_weights.get(t, [])
            if p > 0 and sum(s.probability for s in specs) <= 0:
                raise ValueError(
                    f"new_sensor_weights[{t!r}]: a sensor type that can be added needs a weight mutation"
                )
        check_number(
            "new_sensor_connection_density", self.new_sensor_connection_density, low=0, high=1, low_open=True
        )
        check_number("max_sensors", self.max_sensors, low=1, integer=True)  # the bottom sensor counts
        for name in ("c4", "c5"):
            check_number(name, getattr(self, name), low=0)
        if self.link_weight_proportion is not None:
            check_number("link_weight_proportion", self.link_weight_proportion, low=0, high=1, low_open=True)
