"""NEATConfig: every probability and constant of the NEAT core, defaults from the report.

Defaults are the report's (tables 6-8, section 4.2.2); where the report is silent they are Encog 3.4's
(docs/encog-semantics.md, sections 5-7). Every Encog behaviour that differs from Stanley's NEAT is a named
field, and ``NEATConfig.stanley()`` sets them Stanley's way (NEAT 1.2 defaults, as far as the one
operator per offspring model expresses them).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import Enum, StrEnum
from typing import Any, Optional  # OmegaConf reads Optional[...], not X | None

from neatm.checks import check_number


class WeightMutator(StrEnum):
    # lower-case member names: OmegaConf reads enums by name, so YAML says `perturb`
    perturb = "perturb"  # w += sigma * N(0, 1), clamped to the weight range
    reset = "reset"  # w ~ Uniform[-range, range)


class InitialInnovations(StrEnum):
    """How the links of the initial genomes are numbered (facts sheet (e), "Innovation numbers")."""

    shared = "shared"  # the run-wide innovation table: one connection, one number (neatm, the report)
    per_genome = "per_genome"  # Encog 3.3: consecutive in each genome's creation order, not in the table


class DistanceN(StrEnum):
    """Equation 3's N, the divisor of the excess and disjoint counts."""

    one = "one"  # Encog (the report's runs, NEAT 1.2's code): raw counts
    larger = "larger"  # the report's text: the number of genes of the larger genome
    larger_from_20 = "larger_from_20"  # Stanley's paper: the larger genome's, 1 below 20 genes


class AddNodeWeights(StrEnum):
    encog = "encog"  # in-link: the split link's weight; out-link: +weight_range
    stanley = "stanley"  # in-link: 1.0; out-link: the split link's weight


@dataclass
class WeightMutationSpec:
    """One of table 8's link-weight sub-operators: a mutator applied to a selection of links.

    ``links`` > 0 selects that many distinct links; ``links`` == 0 selects each link with probability
    ``proportion`` (at least one).
    """

    probability: float
    mutator: WeightMutator = WeightMutator.perturb
    sigma: float = 0.0
    links: int = 1
    proportion: float = 0.0

    def __post_init__(self) -> None:
        self.mutator = WeightMutator(self.mutator)
        check_number("weight_mutations.probability", self.probability, low=0)
        check_number("weight_mutations.sigma", self.sigma, low=0)
        check_number("weight_mutations.links", self.links, low=0, integer=True)
        check_number("weight_mutations.proportion", self.proportion, low=0, high=1)
        if self.links == 0 and self.proportion <= 0:
            raise ValueError("weight_mutations: links == 0 needs a proportion in (0, 1]")
        if self.mutator == WeightMutator.perturb and self.sigma <= 0:
            raise ValueError("weight_mutations.sigma must be > 0 for a perturb mutator")


def _table8() -> list[WeightMutationSpec]:
    """Table 8: perturb (sigma 0.004, 0.2) 11.25 % each on 1, 2, 3 links and 2 %; reset 3, 3, 3, 1 %."""
    specs = []
    for sigma in (0.004, 0.2):
        specs += [WeightMutationSpec(0.1125, WeightMutator.perturb, sigma, n) for n in (1, 2, 3)]
        specs.append(WeightMutationSpec(0.1125, WeightMutator.perturb, sigma, 0, 0.02))
    specs += [WeightMutationSpec(0.03, WeightMutator.reset, 0.0, n) for n in (1, 2, 3)]
    specs.append(WeightMutationSpec(0.01, WeightMutator.reset, 0.0, 0, 0.02))
    return specs


@dataclass
class NEATConfig:
    # --- table 6 ---
    population_size: int = 100
    survival_rate: float = 0.3  # truncation selection: parents from the top 30 % of a species
    elite_rate: float = 0.3  # elitism: top 30 % of a species copied unchanged
    c1: float = 1.0  # excess coefficient, equation 3
    c2: float = 1.0  # disjoint coefficient
    c3: float = 0.4  # mean weight difference coefficient
    compat_threshold: float = 3.0  # starting threshold (Encog's default 1.0 is overridden by table 6)
    initial_density: float = 0.5  # probability of each bias/input -> output link in an initial genome
    weight_range: float = 1.0  # weights live in [-weight_range, weight_range]
    # --- table 7: one operator per offspring ---
    p_crossover: float = 0.5
    p_weights: float = 0.493
    p_add_node: float = 0.001
    p_add_link: float = 0.005
    p_remove_link: float = 0.001
    # --- table 8 ---
    weight_mutations: list[WeightMutationSpec] = field(default_factory=_table8)
    # --- Encog values the report does not give (docs/encog-semantics.md sections 3, 5, 6) ---
    activation_cycles: int = 4  # synchronous cycles per activation (section 2.2)
    #: Report section 4.2.2 (Stanley's slope). The report's runs used Encog's ActivationSteepenedSigmoid
    #: with slope 4.9 (facts sheet (e), "Activation").
    sigmoid_slope: float = 4.924273
    max_tries: int = 5  # attempts of add node / add link to find a suitable link or pair
    min_links_remove: int = 5  # remove link leaves genomes with fewer links alone
    elite_min_species_size: int = 6  # elitism only in species with at least this many members (> 5)
    stagnation_generations: int = 15  # a species is dropped after more generations without improvement
    adjust_threshold: bool = True  # move the threshold toward [min_species, max_species] species
    min_species: int = 2
    max_species: int = 40
    threshold_step: float = 0.01
    crossover_redraws: int = 5  # redraws of the second parent while it equals the first
    # --- Encog / Stanley switches (Encog's way by default) ---
    initial_weight_range: Optional[float] = None  # noqa: UP045  # initial weights; None means weight_range
    add_node_weights: AddNodeWeights = AddNodeWeights.encog
    allow_recurrent: bool = True  # Encog adds recurrent links and self-loops; Stanley's XOR does not
    guarantee_input_link: bool = True  # Encog 3.4: an initial genome has at least one input -> output link
    #: Encog 3.3's initial genome (the report's NEAT runs, facts sheet (e), "Initial genome, NEAT control"):
    #: the first candidate link, bias -> output 0, is always created, and there is no input-link
    #: guarantee (set ``guarantee_input_link`` False with it). False: neatm's and Encog 3.4's way, and the
    #: original NEAT-M's (its MMNEATGenome guarantees an input link instead).
    first_link_always: bool = False
    #: Innovation numbers of the initial links. ``shared`` (neatm, the report's reading): registered in
    #: the run-wide table, so one connection has one number in every genome. ``per_genome`` (Encog 3.3,
    #: the report's runs, facts sheet (e), "Innovation numbers of initial links"): each genome numbers its
    #: links consecutively in creation order from its first free number, so one number labels different
    #: connections in different genomes; the table's counter starts above all of them.
    initial_innovations: InitialInnovations = InitialInnovations.shared
    crossover_mutation_prob: float = 0.0  # Stanley: a crossover child is also mutated (1 - mate_only)
    crossover_disable_prob: float = 0.0  # Stanley: 0.75, a gene disabled in either parent is disabled
    crossover_tie_both: bool = False  # Stanley's paper: equal fitness takes unmatched genes from both
    interspecies_mate_rate: float = 0.0  # Stanley: 0.001, the second parent from another species
    #: Equation 3's N. The report's runs used Encog's raw counts (``one``, facts sheet (e), "Speciation
    #: distance"); the report writes N = the number of genes of the larger genome (``larger``, report
    #: equation 3); Stanley's paper uses that from 20 genes on (``larger_from_20``).
    distance_n: DistanceN = DistanceN.one
    no_match_incompatible: bool = True  # Encog: no matching gene means incompatible; Stanley: W = 0
    stagnation_penalty: float = 0.0  # 0: Encog drops stagnant species; > 0: Stanley's share x 0.01
    keep_leaderless_species: bool = False  # Stanley: a species outlives its representative
    elite_max: int = 0  # cap on elites per species; 0 = no cap (Stanley: 1, the champion)
    innovations_per_generation: bool = False  # Stanley: same-generation reuse only
    reevaluate_elites: bool = False  # Encog keeps elites' scores; True re-asks them (noisy fitness)

    def __post_init__(self) -> None:
        self.add_node_weights = AddNodeWeights(self.add_node_weights)
        self.distance_n = DistanceN(self.distance_n)
        self.initial_innovations = InitialInnovations(self.initial_innovations)
        self.weight_mutations = [
            w if isinstance(w, WeightMutationSpec) else WeightMutationSpec(**w) for w in self.weight_mutations
        ]
        check_number("NEATConfig.population_size", self.population_size, low=2, integer=True)
        for name in (
            "survival_rate",
            "elite_rate",
            "initial_density",
            "crossover_mutation_prob",
            "crossover_disable_prob",
            "interspecies_mate_rate",
            "stagnation_penalty",
        ):
            check_number(f"NEATConfig.{name}", getattr(self, name), low=0, high=1)
        for name in ("c1", "c2", "c3", "threshold_step"):
            check_number(f"NEATConfig.{name}", getattr(self, name), low=0)
        check_number("NEATConfig.compat_threshold", self.compat_threshold, low=0, low_open=True)
        check_number("NEATConfig.weight_range", self.weight_range, low=0, low_open=True)
        if self.initial_weight_range is not None:
            check_number("NEATConfig.initial_weight_range", self.initial_weight_range, low=0, low_open=True)
        probs = ("p_crossover", "p_weights", "p_add_node", "p_add_link", "p_remove_link")
        for name in probs:
            check_number(f"NEATConfig.{name}", getattr(self, name), low=0)
        if sum(getattr(self, n) for n in probs) <= 0:
            raise ValueError(f"the operator probabilities {probs} must not all be 0")
        if self.p_weights > 0 and sum(w.probability for w in self.weight_mutations) <= 0:
            raise ValueError("weight_mutations: p_weights > 0 needs a sub-operator with probability > 0")
        for name in ("activation_cycles", "max_tries", "elite_min_species_size", "min_species"):
            check_number(f"NEATConfig.{name}", getattr(self, name), low=1, integer=True)
        for name in ("min_links_remove", "stagnation_generations", "crossover_redraws", "elite_max"):
            check_number(f"NEATConfig.{name}", getattr(self, name), low=0, integer=True)
        check_number("NEATConfig.max_species", self.max_species, low=self.min_species, integer=True)
        check_number("NEATConfig.sigmoid_slope", self.sigmoid_slope, low=0, low_open=True)

    @property
    def init_weight_range(self) -> float:
        return self.weight_range if self.initial_weight_range is None else self.initial_weight_range

    @classmethod
    def stanley(cls, **overrides: Any) -> NEATConfig:
        """Stanley's NEAT 1.2 settings (test.ne, used for XOR) in this operator model.

        Per offspring: add node 3 %, add link 5 % (up to 20 tries, no recurrent links), otherwise 75 %
        crossover, whose child is also mutated unless a 20 % mate-only draw, and 25 % weight mutation of
        every link. Threshold 3.0 fixed, fully connected start, champion-only elitism, survival threshold
        20 %, species outlive their representative, innovations reused within a generation only,
        disabled-gene rule 75 %, interspecies mating 0.1 %. Stanley's weights are unbounded; here they
        are clamped to [-5, 5] (Encog <= 3.3's range) and perturbed by N(0, 1), close to NEAT 1.2's
        uniform +-2.5.
        """
        structural = 0.03 + 0.05
        values: dict[str, Any] = dict(
            population_size=150,
            survival_rate=0.2,
            elite_rate=1.0,
            elite_max=1,
            compat_threshold=3.0,
            adjust_threshold=False,
            initial_density=1.0,
            weight_range=5.0,
            initial_weight_range=1.0,
            p_crossover=0.75 * (1 - structural),
            p_weights=0.25 * (1 - structural),
            p_add_node=0.03,
            p_add_link=0.05,
            p_remove_link=0.0,
            weight_mutations=[
                WeightMutationSpec(0.9, WeightMutator.perturb, 1.0, 0, 1.0),
                WeightMutationSpec(0.1, WeightMutator.reset, 0.0, 0, 0.1),
            ],
            max_tries=20,  # newlink_tries
            crossover_mutation_prob=0.8,
            crossover_disable_prob=0.75,
            crossover_tie_both=False,  # NEAT 1.2's code favours the smaller genome on a tie, as Encog
            interspecies_mate_rate=0.001,
            distance_n=DistanceN.one,  # NEAT 1.2's code divides by 1.0
            no_match_incompatible=False,
            add_node_weights=AddNodeWeights.stanley,
            allow_recurrent=False,
            guarantee_input_link=False,
            innovations_per_generation=True,
            keep_leaderless_species=True,
            stagnation_penalty=0.01,  # dropoff_age 15
        )
        values.update(overrides)
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able values (enums as their strings)."""
        return _plain(dataclasses.asdict(self))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> NEATConfig:
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown NEATConfig fields: {unknown}")
        return cls(**data)


def _plain(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value
