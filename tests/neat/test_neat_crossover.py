"""Crossover alignment by innovation number, structure from the favoured parent (Encog semantics)."""

import numpy as np

from neatm.neat import Crossover, Genome, LinkGene, NEATConfig, NodeGene, NodeType
from neatm.neat.crossover import favoured_parent


def genome(gid, links, hidden=(), fitness=1.0):
    nodes = [NodeGene(0, NodeType.BIAS, 0), NodeGene(1, NodeType.INPUT, 1), NodeGene(2, NodeType.INPUT, 2)]
    nodes += [NodeGene(3, NodeType.OUTPUT, 3)] + [NodeGene(h, NodeType.HIDDEN, h) for h in hidden]
    return Genome(gid, nodes, [LinkGene(*lk) for lk in links], fitness=fitness)


# innovation, source, target, weight, enabled
MOM = [(10, 1, 3, 0.1, True), (11, 2, 3, 0.2, False), (13, 1, 7, 0.3, True), (14, 7, 3, 0.4, True)]
DAD = [(10, 1, 3, -0.1, True), (11, 2, 3, -0.2, True), (12, 0, 3, -0.5, True), (15, 2, 8, 0.6, True)]


def test_child_has_exactly_the_fitter_parents_innovations(make_ctx):
    mom, dad = genome(1, MOM, hidden=(7,), fitness=2.0), genome(2, DAD, hidden=(8,), fitness=1.0)
    seen = set()
    for seed in range(40):
        child = Crossover()([mom, dad], make_ctx(seed=seed))
        assert [lk.innovation for lk in child.links] == [10, 11, 13, 14]
        assert [nd.id for nd in child.nodes] == [0, 1, 2, 3, 7]  # hidden 8 was only used by dad's gene 15
        by_innov = {lk.innovation: lk for lk in child.links}
        # matching genes come whole (weight and flag together) from one parent
        seen.add((by_innov[10].weight, by_innov[11].weight, by_innov[11].enabled))
        assert (by_innov[13].weight, by_innov[14].weight) == (0.3, 0.4)
        assert np.isnan(child.fitness)  # its birth generation is set by reproduction, for every child
    assert {(w, e) for _, w, e in seen} == {(0.2, False), (-0.2, True)}
    assert {w for w, _, _ in seen} == {0.1, -0.1}


def test_dad_fitter_gives_dads_structure(make_ctx):
    mom, dad = genome(1, MOM, hidden=(7,), fitness=1.0), genome(2, DAD, hidden=(8,), fitness=5.0)
    child = Crossover()([mom, dad], make_ctx())
    assert [lk.innovation for lk in child.links] == [10, 11, 12, 15]
    assert [nd.id for nd in child.nodes] == [0, 1, 2, 3, 8]


def test_tie_goes_to_fewer_links_then_a_coin():
    rng = np.random.default_rng(0)
    small, big = genome(1, MOM[:2]), genome(2, DAD)
    assert favoured_parent(big, small, rng)[0] is small
    a, b = genome(1, MOM), genome(2, DAD)
    picks = {favoured_parent(a, b, rng)[0].id for _ in range(50)}
    assert picks == {1, 2}


def test_stanley_options_tie_both_and_disable_rule(make_ctx):
    cfg = NEATConfig(crossover_tie_both=True, crossover_disable_prob=1.0)
    mom, dad = genome(1, MOM, hidden=(7,), fitness=1.0), genome(2, DAD, hidden=(8,), fitness=1.0)
    innovations = set()
    for seed in range(30):
        child = Crossover()([mom, dad], make_ctx(cfg, seed=seed))
        by_innov = {lk.innovation: lk for lk in child.links}
        assert not by_innov[11].enabled  # disabled in mom: always disabled with probability 1
        innovations |= set(by_innov)
        ids = {nd.id for nd in child.nodes}
        assert {lk.source for lk in child.links} | {lk.target for lk in child.links} <= ids
    assert innovations == {10, 11, 12, 13, 14, 15}  # unmatched genes of both parents appear
