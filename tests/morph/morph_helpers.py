"""Hand-built NEAT-M genomes and reproduction contexts for the morph tests."""

from __future__ import annotations

import itertools

import numpy as np

from neatm.morph.genes import with_morphology
from neatm.neat.config import NEATConfig
from neatm.neat.context import ReproductionContext
from neatm.neat.genome import Genome, LinkGene, NodeGene, NodeType
from neatm.neat.innovation import InnovationTable
from neatm.sim.morphology import Morphology


def genome_with(morphology: Morphology, n_outputs: int = 2, n_hidden: int = 0, genome_id: int = 0) -> Genome:
    """Bias, the inputs, outputs and ``n_hidden`` hidden nodes; every input linked to output 0."""
    n_in = morphology.n_inputs
    nodes = [NodeGene(n_in, NodeType.BIAS, 0)]
    nodes += [NodeGene(k, NodeType.INPUT, k + 1) for k in range(n_in)]
    nodes += [NodeGene(n_in + 1 + j, NodeType.OUTPUT, n_in + 1 + j) for j in range(n_outputs)]
    first_hidden = n_in + 1 + n_outputs
    nodes += [NodeGene(first_hidden + h, NodeType.HIDDEN, first_hidden + h) for h in range(n_hidden)]
    innovation = first_hidden + n_hidden
    links = [LinkGene(innovation + k, k, n_in + 1, 0.5, True) for k in range(n_in)]
    return with_morphology(Genome(genome_id, nodes, links), morphology)


def context(genome: Genome, seed: int = 0, config: NEATConfig | None = None) -> ReproductionContext:
    ids = itertools.count(1000)
    return ReproductionContext(
        rng=np.random.default_rng(seed),
        innovations=InnovationTable.for_genome(genome),
        config=config or NEATConfig(),
        generation=1,
        new_genome_id=lambda: next(ids),
    )
