"""Genes and genomes: the data every other part of neatm reads.

A genome is a list of node genes and a list of link genes. Node order follows Encog's invariant
(bias first, then the inputs in input-column order, then the outputs, then the hidden nodes); code that
needs the inputs or outputs asks for them by type, so NEAT-M can append input nodes without renumbering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any


class NodeType(IntEnum):
    BIAS = 0
    INPUT = 1
    OUTPUT = 2
    HIDDEN = 3


@dataclass(slots=True)
class NodeGene:
    """A node. ``payload`` carries extra typed fields the NEAT core copies without reading.

    The payload must be immutable (a frozen dataclass, say): genomes share it on copy. NEAT-M puts the
    sensor (type, bearing, orientation) of an input node there.
    """

    id: int
    type: NodeType
    innovation: int
    payload: Any = None


@dataclass(slots=True)
class LinkGene:
    innovation: int
    source: int
    target: int
    weight: float
    enabled: bool = True


@dataclass
class Genome:
    id: int
    nodes: list[NodeGene]
    links: list[LinkGene]
    fitness: float = math.nan
    adjusted_fitness: float = math.nan
    birth_generation: int = 0
    species_id: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def input_nodes(self) -> list[NodeGene]:
        """Input nodes in input-column order: column k of an input vector feeds ``input_nodes[k]``."""
        return [n for n in self.nodes if n.type == NodeType.INPUT]

    @property
    def output_nodes(self) -> list[NodeGene]:
        return [n for n in self.nodes if n.type == NodeType.OUTPUT]

    @property
    def hidden_nodes(self) -> list[NodeGene]:
        return [n for n in self.nodes if n.type == NodeType.HIDDEN]

    @property
    def bias_node(self) -> NodeGene:
        return next(n for n in self.nodes if n.type == NodeType.BIAS)

    @property
    def n_inputs(self) -> int:
        return sum(1 for n in self.nodes if n.type == NodeType.INPUT)

    @property
    def n_outputs(self) -> int:
        return sum(1 for n in self.nodes if n.type == NodeType.OUTPUT)

    @property
    def enabled_links(self) -> list[LinkGene]:
        return [lk for lk in self.links if lk.enabled]

    def node(self, node_id: int) -> NodeGene:
        for n in self.nodes:
            if n.id == node_id:
                return n
        raise KeyError(node_id)

    def copy(self, new_id: int | None = None) -> Genome:
        """A deep copy of the genes (payloads are immutable and shared); scores and species are cleared."""
        return Genome(
            id=self.id if new_id is None else new_id,
            nodes=[NodeGene(n.id, n.type, n.innovation, n.payload) for n in self.nodes],
            links=[LinkGene(lk.innovation, lk.source, lk.target, lk.weight, lk.enabled) for lk in self.links],
            birth_generation=self.birth_generation,
            extra=dict(self.extra),
        )
