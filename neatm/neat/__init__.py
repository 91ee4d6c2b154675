"""NEAT, task-agnostic: genes, operators, crossover, speciation, the ask/tell Population."""

from .activation import STEEPENED_SLOPE, activate, steepened_sigmoid
from .config import (
    AddNodeWeights,
    DistanceN,
    InitialInnovations,
    NEATConfig,
    WeightMutationSpec,
    WeightMutator,
)
from .context import Operator, ReproductionContext, weighted_choice
from .crossover import Crossover
from .genome import Genome, LinkGene, NodeGene, NodeType
from .innovation import InnovationTable
from .operators import (
    AddLink,
    AddNode,
    PerturbWeight,
    RemoveLink,
    ResetWeight,
    SelectFixed,
    SelectProportion,
    WeightMutation,
    default_operators,
)
from .population import Population, evolve, minimal_genome
from .serialization import (
    PayloadCodec,
    PopulationFileError,
    genome_from_dict,
    genome_to_dict,
    load_genome,
    save_genome,
)
from .speciation import Species, neat_distance

__all__ = [
    "STEEPENED_SLOPE",
    "AddLink",
    "AddNode",
    "AddNodeWeights",
    "Crossover",
    "DistanceN",
    "Genome",
    "InitialInnovations",
    "InnovationTable",
    "LinkGene",
    "NEATConfig",
    "NodeGene",
    "NodeType",
    "Operator",
    "PayloadCodec",
    "PerturbWeight",
    "Population",
    "PopulationFileError",
    "RemoveLink",
    "ReproductionContext",
    "ResetWeight",
    "SelectFixed",
    "SelectProportion",
    "Species",
    "WeightMutation",
    "WeightMutationSpec",
    "WeightMutator",
    "activate",
    "default_operators",
    "evolve",
    "genome_from_dict",
    "genome_to_dict",
    "load_genome",
    "minimal_genome",
    "neat_distance",
    "save_genome",
    "steepened_sigmoid",
    "weighted_choice",
]
