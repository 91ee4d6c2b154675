"""The small world shared by the evaluator tests, and a genome whose network ignores its sensors."""

from __future__ import annotations

from neatm.evaluate import EvaluatorConfig, GenomeDecoder
from neatm.morph import seed_genome
from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome, LinkGene
from neatm.sim import KHEPERA, TaskConfig
from neatm.sim.presets import world_config

#: 4 x 4 m arena, 1.5 m target area: resources start close enough to be collected in 80 steps.
SIM = world_config("neatm", arena={"arena_size": 4.0, "target_depth": 1.5})
TASK = TaskConfig(name="test", n_small=3, n_medium=2, n_large=0, n_robots=8, max_steps=80)
RUNS = 3
#: Genomes decoded as a run with the default configs decodes them.
DECODER = GenomeDecoder.for_run(NEATConfig(), EvaluatorConfig())


def forward_genome(genome_id: int = 0) -> Genome:
    """Khepera robots whose network drives both wheels forward whatever they sense (bias -> outputs)."""
    genome = seed_genome(KHEPERA)
    genome.id = genome_id
    bias = genome.bias_node.id
    genome.links = [LinkGene(i, bias, out.id, 1.0) for i, out in enumerate(genome.output_nodes)]
    return genome
