"""The NEAT core's protocol switches (facts sheet (e)): initial innovation numbering, Encog 3.3's first
link, equation 3's N. Each changes what it names and nothing else; today's values are the defaults."""

import numpy as np
import pytest

from neatm.neat import AddLink, Genome, LinkGene, NEATConfig, Population, ReproductionContext, neat_distance
from neatm.neat.genome import NodeType

from .neat_helpers import Ids, assert_valid

N_IN, N_OUT = 3, 2  # NEAT-M's minimal genome: bias, bottom, IR, ultrasonic; two wheels


def creation_order(genome: Genome) -> list[tuple[int, int]]:
    """(source position, output position) of each link, in innovation order."""
    sources = [n.id for n in genome.nodes if n.type in (NodeType.BIAS, NodeType.INPUT)]
    outputs = [n.id for n in genome.output_nodes]
    return [(sources.index(lk.source), outputs.index(lk.target)) for lk in genome.links]


def test_per_genome_numbers_are_encogs_on_a_hand_example():
    # Encog 3.3 (encog-neat-semantics.md 1.3): bias innovation 0, inputs 1..3, outputs 4, 5; links are
    # numbered by a genome-local counter from in + out + 1 = 6, in creation order (bias first, then
    # the inputs, each over the outputs). Fully connected, link (source i, output j) is 6 + 2 i + j.
    full = Population(
        NEATConfig(population_size=3, initial_density=1.0, initial_innovations="per_genome"), N_IN, N_OUT, 0
    )
    for g in full.genomes:
        assert [n.innovation for n in g.nodes] == [0, 1, 2, 3, 4, 5]
        assert [(lk.innovation, pos) for lk, pos in zip(g.links, creation_order(g), strict=True)] == [
            (6 + 2 * i + j, (i, j)) for i in range(N_IN + 1) for j in range(N_OUT)
        ]
    # At density 0.5 each genome counts 6, 7, 8, ... over the links it happens to create, so one number
    # names different connections in different genomes.
    pop = Population(NEATConfig(population_size=30, initial_innovations="per_genome"), N_IN, N_OUT, 1)
    meaning: dict[int, set[tuple[int, int]]] = {}
    for g in pop.genomes:
        assert [lk.innovation for lk in g.links] == list(range(6, 6 + len(g.links)))
        assert creation_order(g) == sorted(creation_order(g))  # creation order, the guarantee link last
        for lk in g.links:
            meaning.setdefault(lk.innovation, set()).add((lk.source, lk.target))
    assert len(meaning[6]) > 1


def test_per_genome_numbering_changes_only_the_numbers():
    shared = Population(NEATConfig(population_size=20), N_IN, N_OUT, 5)
    local = Population(NEATConfig(population_size=20, initial_innovations="per_genome"), N_IN, N_OUT, 5)
    for a, b in zip(shared.genomes, local.genomes, strict=True):
        key = lambda g: sorted((lk.source, lk.target, lk.weight) for lk in g.links)  # noqa: E731
        assert key(a) == key(b)
    # shared: one connection, one number in every genome
    numbers = {}
    for g in shared.genomes:
        for lk in g.links:
            assert numbers.setdefault((lk.source, lk.target), lk.innovation) == lk.innovation


def test_per_genome_table_starts_above_every_local_number():
    cfg = NEATConfig(population_size=10, initial_density=1.0, initial_innovations="per_genome")
    pop = Population(cfg, N_IN, N_OUT, 0)
    highest = max(lk.innovation for g in pop.genomes for lk in g.links)
    assert pop.innovations.next_innovation > highest
    # an initial connection re-created by add link gets a fresh number from the table (Encog)
    g = pop.genomes[0].copy()
    bias, out0 = g.bias_node.id, g.output_nodes[0].id
    g.links = [lk for lk in g.links if (lk.source, lk.target) != (bias, out0)]
    assert pop.innovations.link(bias, out0) > highest
    ctx = ReproductionContext(np.random.default_rng(0), pop.innovations, cfg, 1, Ids())
    for _ in range(20):
        assert_valid(AddLink()(pop.genomes[:1], ctx), cfg)


def test_first_link_always_is_encog_33s_bias_to_output_0():
    cfg = NEATConfig(
        population_size=40,
        initial_density=0.2,
        first_link_always=True,
        guarantee_input_link=False,
        initial_innovations="per_genome",
    )
    pop = Population(cfg, N_IN, N_OUT, 3)
    for g in pop.genomes:
        first = g.links[0]
        assert (first.source, first.target, first.innovation) == (g.bias_node.id, g.output_nodes[0].id, 6)
    # without an input-link guarantee some genomes have bias links only
    assert any(all(lk.source == g.bias_node.id for lk in g.links) for g in pop.genomes)
    # today's initial genomes: no bias -> output 0 guarantee, always an input link
    today = Population(NEATConfig(population_size=40, initial_density=0.2), N_IN, N_OUT, 3)
    assert all(any(lk.source != g.bias_node.id for lk in g.links) for g in today.genomes)
    assert not all(any(lk.source == g.bias_node.id for lk in g.links) for g in today.genomes)


def genome(innovations):
    nodes = Population(NEATConfig(population_size=2), 1, 1, 0).genomes[0].nodes
    return Genome(0, nodes, [LinkGene(i, 0, 2, 0.5) for i in innovations])


@pytest.mark.parametrize(
    ("mode", "expected"),
    [("one", 1.0 * 4 + 0.0), ("larger", 4 / 6), ("larger_from_20", 1.0 * 4)],
)
def test_equation_3_n(mode, expected):
    a, b = genome([1, 2, 3, 4, 5, 6]), genome([1, 2])  # 4 excess, 2 matching at weight difference 0
    assert neat_distance(a, b, NEATConfig(distance_n=mode)) == pytest.approx(expected)


def test_equation_3_n_rejects_unknown_modes():
    with pytest.raises(ValueError, match="DistanceN"):
        NEATConfig(distance_n="smaller")
