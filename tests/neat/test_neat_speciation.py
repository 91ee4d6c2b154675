"""Equation 3 on hand-computed cases, and species bookkeeping."""

import math

import numpy as np
import pytest

from neatm.neat import Genome, LinkGene, NEATConfig, NodeGene, NodeType, neat_distance
from neatm.neat.speciation import Speciation


def g(links, gid=0, fitness=1.0):
    nodes = [NodeGene(0, NodeType.BIAS, 0), NodeGene(1, NodeType.OUTPUT, 1)]
    return Genome(gid, nodes, [LinkGene(i, 0, 1, w) for i, w in links], fitness=fitness)


def test_distance_hand_computed():
    cfg = NEATConfig()
    a = g([(1, 0.5), (2, -0.5), (4, 0.0), (7, 1.0)])
    b = g([(1, 0.0), (3, 0.2), (4, 1.0)])
    # matching 1 and 4: W = (0.5 + 1.0) / 2; disjoint 2 and 3; excess 7
    assert neat_distance(a, b, cfg) == pytest.approx(1 * 1 + 1 * 2 + 0.4 * 0.75)
    assert neat_distance(b, a, cfg) == pytest.approx(neat_distance(a, b, cfg))
    assert neat_distance(a, a, cfg) == 0.0
    custom = NEATConfig(c1=2.0, c2=0.5, c3=1.0)
    assert neat_distance(a, b, custom) == pytest.approx(2 * 1 + 0.5 * 2 + 0.75)


def test_distance_without_matching_genes():
    a, b = g([(1, 0.5)]), g([(2, 0.5), (3, 0.1)])
    assert neat_distance(a, b, NEATConfig()) == math.inf  # Encog: incompatible
    # Stanley: W = 0, so D = 1 disjoint (1) and E = 2 excess (2, 3)
    assert neat_distance(a, b, NEATConfig(no_match_incompatible=False)) == pytest.approx(3.0)


def test_distance_normalisation_for_large_genomes():
    cfg = NEATConfig(distance_n="larger_from_20")
    a = g([(i, 0.0) for i in range(20)])
    b = g([(i, 0.0) for i in range(10)])
    assert neat_distance(a, b, cfg) == pytest.approx(10 / 20)
    small_a, small_b = g([(1, 0.0), (2, 0.0)]), g([(1, 0.0)])
    assert neat_distance(small_a, small_b, cfg) == pytest.approx(1.0)


def population(n, seed, spread=3.0):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        innovs = sorted(rng.choice(12, size=int(rng.integers(1, 8)), replace=False))
        out.append(
            g(
                [(int(k), float(rng.uniform(-1, 1))) for k in innovs],
                gid=i,
                fitness=float(rng.uniform(0, spread)),
            )
        )
    return out


@pytest.mark.parametrize("seed", range(5))
def test_bookkeeping_over_generations(seed):
    cfg = NEATConfig(population_size=60)
    sp = Speciation(cfg, lambda a, b: neat_distance(a, b, cfg))
    genomes = population(60, seed)
    next_id = 60
    for _ in range(6):
        best = max(genomes, key=lambda x: x.fitness)
        sp.speciate(genomes, best)
        assert sum(s.offspring_count for s in sp.species) == cfg.population_size
        assert all(s.offspring_count > 0 for s in sp.species)
        members = [m.id for s in sp.species for m in s.members]
        assert len(members) == len(set(members))  # each genome in at most one species
        for s in sp.species:
            assert s.leader in s.members
            assert s.leader.fitness == max(m.fitness for m in s.members)
            assert [m.fitness for m in s.members] == sorted((m.fitness for m in s.members), reverse=True)
            assert all(m.species_id == s.id for m in s.members)
        assert any(best is m for s in sp.species for m in s.members)
        # next generation: keep the leaders, replace the rest
        leaders = [s.leader for s in sp.species]
        fresh = population(60 - len(leaders), seed * 100 + next_id)
        for f in fresh:
            f.id, next_id = next_id, next_id + 1
        genomes = leaders + fresh


def test_threshold_moves_toward_the_species_window():
    cfg = NEATConfig(population_size=40, min_species=2, max_species=3)
    sp = Speciation(cfg, lambda a, b: neat_distance(a, b, cfg))
    one = [g([(1, 0.0)], gid=i, fitness=1.0) for i in range(40)]
    sp.speciate(one, one[0])
    assert sp.threshold == pytest.approx(3.0 - 0.01)  # no species survived the reset yet: fewer than 2
    many = [g([(i, 0.0)], gid=100 + i, fitness=1.0) for i in range(40)]
    sp.speciate(many, many[0])
    assert len(sp.species) > 3
    before = sp.threshold
    sp.speciate(many, many[0])
    assert sp.threshold == pytest.approx(before + 0.01)
    fixed = NEATConfig(population_size=40, adjust_threshold=False)
    sp = Speciation(fixed, lambda a, b: neat_distance(a, b, fixed))
    sp.speciate(one, one[0])
    assert sp.threshold == 3.0


def test_stagnant_species_are_dropped_but_not_the_best():
    cfg = NEATConfig(population_size=20, stagnation_generations=2, adjust_threshold=False)
    sp = Speciation(cfg, lambda a, b: neat_distance(a, b, cfg))
    a = [g([(1, 0.0)], gid=i, fitness=5.0) for i in range(10)]
    b = [g([(2, 0.0)], gid=10 + i, fitness=1.0) for i in range(10)]
    sp.speciate(a + b, a[0])
    best_id, weak_id = a[0].species_id, b[0].species_id
    for _ in range(3):
        sp.speciate(a + b, a[0])
    ids = [s.id for s in sp.species]
    assert best_id in ids  # never improves either, but holds the best genome
    assert weak_id not in ids
    assert all(b[0] not in s.members for s in sp.species)  # the stagnant leader went with its species
    assert b[0].species_id is None
    assert sum(s.offspring_count for s in sp.species) == 20


def test_stanley_stagnation_penalty_keeps_the_species_with_a_cut_share():
    cfg = NEATConfig(
        population_size=200, stagnation_generations=2, adjust_threshold=False, stagnation_penalty=0.01
    )
    sp = Speciation(cfg, lambda a, b: neat_distance(a, b, cfg))
    a = [g([(1, 0.0)], gid=i, fitness=1.0) for i in range(10)]
    b = [g([(2, 0.0)], gid=10 + i, fitness=1.0) for i in range(10)]
    sp.speciate(a + b, a[0])
    assert {s.leader.id: s.offspring_count for s in sp.species} == {0: 100, 10: 100}
    for _ in range(3):
        sp.speciate(a + b, a[0])
    by_leader = {s.leader.id: s for s in sp.species}
    assert by_leader[10].share == pytest.approx(0.01)  # stagnant: share x 0.01, but still there
    assert by_leader[10].offspring_count == 2  # round(0.01 / 1.01 * 200)
    assert by_leader[0].offspring_count == 198  # the best species is never penalised


def test_all_zero_fitness_divides_evenly():
    cfg = NEATConfig(population_size=30, adjust_threshold=False)
    sp = Speciation(cfg, lambda a, b: neat_distance(a, b, cfg))
    genomes = [g([(k % 3, 0.0)], gid=k, fitness=0.0) for k in range(30)]
    sp.speciate(genomes, genomes[0])
    assert len(sp.species) == 3  # innovations 0, 1, 2 share no gene: incompatible
    assert [s.offspring_count for s in sp.species] == [10, 10, 10]
