"""NEAT, task-agnostic: genes, operators, crossover, speciation, the ask/tell Population."""

from .activation import STEEPENED_SLOPE, activate, steepened_sigmoid
from .genome import Genome, LinkGene, NodeGene, NodeType

__all__ = ["STEEPENED_SLOPE", "Genome", "LinkGene", "NodeGene", "NodeType", "activate", "steepened_sigmoid"]
