"""A small world where things happen within a few dozen steps, and genomes of both methods."""

from __future__ import annotations

import pytest

from neatm.morph import make_population, seed_genome
from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome, LinkGene
from neatm.sim import KHEPERA, SimConfig, TaskConfig

#: 4 x 4 m arena, 1.5 m target area: resources start close enough to be collected in 80 steps.
SIM = SimConfig(arena_size=4.0, target_depth=1.5)
TASK = TaskConfig(name="test", n_small=3, n_medium=2, n_large=0, n_robots=8, max_steps=80)
RUNS = 3


@pytest.fixture(scope="session")
def genomes() -> list[Genome]:
    """Random initial genomes: three NEAT-M ones (minimal morphology), three on the Khepera morphology."""
    neatm = make_population("neatm", NEATConfig(), seed=0).ask()[:3]
    neat = make_population("neat", NEATConfig(), morphology="khepera", seed=0).ask()[:3]
    return neatm + neat


def forward_genome(genome_id: int = 0) -> Genome:
    """Khepera robots whose network drives both wheels forward whatever they sense (bias -> outputs)."""
    genome = seed_genome(KHEPERA)
    genome.id = genome_id
    bias = genome.bias_node.id
    genome.links = [LinkGene(i, bias, out.id, 1.0) for i, out in enumerate(genome.output_nodes)]
    return genome
