"""One generation from the last: the carried best, per-species elites, truncation, one operator per child."""

import numpy as np
import pytest

from neatm.neat import Genome, InnovationTable, LinkGene, NEATConfig, NodeGene, NodeType, ReproductionContext
from neatm.neat.reproduction import Reproduction
from neatm.neat.speciation import Species

from .neat_helpers import Ids


def genome(gid, fitness):
    nodes = [NodeGene(0, NodeType.BIAS, 0), NodeGene(1, NodeType.OUTPUT, 1)]
    return Genome(gid, nodes, [LinkGene(5, 0, 1, 0.1)], fitness=fitness)


class Tag:
    """A mutation that records its parent in the child."""

    n_parents = 1

    def __call__(self, parents, ctx):
        child = parents[0].copy(ctx.new_genome_id())
        child.extra["parent"] = parents[0].id
        return child


class Mate:
    n_parents = 2

    def __call__(self, parents, ctx):
        child = parents[0].copy(ctx.new_genome_id())
        child.extra["parents"] = sorted(p.id for p in parents)
        return child


def ctx(cfg, seed=0):
    return ReproductionContext(np.random.default_rng(seed), InnovationTable(10, 10), cfg, 3, Ids())


def species(sid, ids_fitness, count):
    members = [genome(i, f) for i, f in ids_fitness]
    return Species(sid, members[0], members, offspring_count=count)


def test_elites_truncation_and_exact_size():
    cfg = NEATConfig(population_size=20)
    big = species(0, [(i, 10.0 - i) for i in range(10)], 14)  # 10 members: 3 elites, parents from top 3
    small = species(1, [(100 + i, 1.0 - 0.1 * i) for i in range(5)], 6)  # 5 members: no elites, top 1
    best = big.members[0]
    new = Reproduction([(1.0, Tag())]).next_generation([big, small], best, ctx(cfg))
    assert len(new) == 20 and new[0] is best
    assert len({g.id for g in new}) == 20
    carried = [g for g in new if not g.extra]
    assert [g.id for g in carried] == [0, 1, 2]  # the best, then the big species' other two elites
    children = [g for g in new if g.extra]
    assert all(np.isnan(g.fitness) and g.birth_generation == 3 for g in children)
    assert {g.extra["parent"] for g in children} <= {0, 1, 2, 100}
    assert any(g.extra["parent"] == 100 for g in children)  # small species: only its champion breeds
    # the best is carried without using up its species' quota: 14 - 2 elites = 12 children from big
    # and 6 from small would be 21 with the best; the last child is dropped (Encog's pop-size cut)
    assert sum(g.extra["parent"] == 100 for g in children) == 5


def test_crossover_needs_two_members_and_a_distinct_mate():
    cfg = NEATConfig(population_size=8, survival_rate=1.0)
    lone = species(0, [(1, 1.0)], 4)
    pair = species(1, [(2, 1.0), (3, 0.5)], 4)
    new = Reproduction([(0.5, Mate()), (0.5, Tag())]).next_generation([lone, pair], lone.members[0], ctx(cfg))
    kids = [g for g in new if g.extra]
    assert len(new) == 8
    from_lone = [g for g in kids if g.extra.get("parent") == 1]
    assert len(from_lone) == 4 and not any("parents" in g.extra and 1 in g.extra["parents"] for g in kids)
    assert all(g.extra["parents"] == [2, 3] for g in kids if "parents" in g.extra)


def test_an_unsatisfiable_operator_set_fails_clearly():
    cfg = NEATConfig(population_size=4)
    lone = species(0, [(1, 1.0)], 4)
    with pytest.raises(RuntimeError, match="could not produce a child"):
        Reproduction([(1.0, Mate())]).next_generation([lone], lone.members[0], ctx(cfg))
