"""Operator invariants: clamped weights, no duplicate links, no link into inputs or the bias, add node,
remove link, and the innovation table's reuse of the same numbers for the same change."""

import numpy as np
import pytest

from neatm.neat import (
    AddLink,
    AddNode,
    AddNodeWeights,
    Crossover,
    InnovationTable,
    LinkGene,
    NEATConfig,
    NodeGene,
    NodeType,
    SelectProportion,
    WeightMutation,
    WeightMutationSpec,
    minimal_genome,
    weighted_choice,
)
from neatm.neat.operators import PerturbWeight, RemoveLink, ResetWeight, SelectFixed

from .neat_helpers import assert_valid


def connected(n_in=3, n_out=2, innovations=None, weight=0.5):
    """Every bias/input -> output link, numbered by ``innovations``."""
    table = InnovationTable(100, 100) if innovations is None else innovations
    g = minimal_genome(n_in, n_out)
    g.id = 1
    for s in g.nodes[: 1 + n_in]:
        for t in g.output_nodes:
            g.links.append(LinkGene(table.link(s.id, t.id), s.id, t.id, weight))
    return g, table


def test_innovation_table_reuses_numbers():
    t = InnovationTable(10, 20)
    a = t.link(1, 5)
    assert t.link(1, 5) == a and t.link(5, 1) != a
    split = t.split(1, 5)
    assert t.split(1, 5) == split
    node, _, in_link, out_link = split
    assert node >= 10 and t.link(1, node) == in_link and t.link(node, 5) == out_link
    fresh = t.new_node()
    assert fresh[0] not in (node,) and fresh[1] not in split
    assert InnovationTable.from_dict(t.to_dict()).to_dict() == t.to_dict()


def test_selectors():
    links = [LinkGene(i, 0, 1, 0.0) for i in range(50)]
    rng = np.random.default_rng(1)
    for n in (1, 2, 3):
        chosen = SelectFixed(n)(links, rng)
        assert len(chosen) == n and len({id(c) for c in chosen}) == n
    assert len(SelectFixed(3)(links[:2], rng)) == 2
    assert SelectFixed(1)([], rng) == []
    sizes = [len(SelectProportion(0.02)(links, rng)) for _ in range(2000)]
    assert min(sizes) >= 1  # never empty
    assert np.mean(sizes) == pytest.approx(50 * 0.02 + 0.98**50, rel=0.1)


def test_weight_mutators_clamp_and_keep_enabled_flags():
    rng = np.random.default_rng(2)
    links = [LinkGene(i, 0, 1, 0.99, enabled=i % 2 == 0) for i in range(200)]
    PerturbWeight(5.0)(links, rng, 1.0)
    assert all(-1.0 <= lk.weight <= 1.0 for lk in links)
    assert {abs(lk.weight) for lk in links} & {1.0}  # big perturbations hit the bound
    ResetWeight()(links, rng, 0.5)
    assert all(-0.5 <= lk.weight < 0.5 for lk in links)
    assert [lk.enabled for lk in links] == [i % 2 == 0 for i in range(200)]


def test_weight_mutation_changes_only_selected_links(make_ctx):
    g, _ = connected(4, 2)
    op = WeightMutation([WeightMutationSpec(1.0, "perturb", 0.1, links=2)])
    child = op([g], make_ctx())
    changed = [a.weight != b.weight for a, b in zip(g.links, child.links, strict=True)]
    assert sum(changed) == 2
    assert all(lk.weight == 0.5 for lk in g.links)  # parent untouched
    assert child.id != g.id


@pytest.mark.parametrize("mode", list(AddNodeWeights))
def test_add_node_splits_an_enabled_non_bias_link(make_ctx, mode):
    cfg = NEATConfig(add_node_weights=mode)
    g, table = connected(3, 2)
    ctx = make_ctx(cfg, innovations=table)
    child = AddNode()([g], ctx)
    assert_valid(child, cfg)
    (hidden,) = child.hidden_nodes
    disabled = [lk for lk in child.links if not lk.enabled]
    assert len(disabled) == 1 and disabled[0].source != child.bias_node.id
    old = disabled[0]
    into = next(lk for lk in child.links if lk.target == hidden.id)
    out = next(lk for lk in child.links if lk.source == hidden.id)
    assert (into.source, out.target) == (old.source, old.target)
    if mode == AddNodeWeights.encog:
        assert (into.weight, out.weight) == (old.weight, cfg.weight_range)
    else:
        assert (into.weight, out.weight) == (1.0, old.weight)
    # the same split in another genome gets the same ids
    for seed in range(20):
        other = AddNode()([g], make_ctx(cfg, seed=seed, innovations=table))
        lk = next(lk for lk in other.links if not lk.enabled)
        if (lk.source, lk.target) == (old.source, old.target):
            assert other.hidden_nodes[0].id == hidden.id
            assert sorted(x.innovation for x in other.links) == sorted(x.innovation for x in child.links)
            break
    else:
        pytest.fail("no seed split the same link")


def test_add_node_leaves_bias_only_genomes_alone(make_ctx):
    g = minimal_genome(2, 1)
    g.links = [LinkGene(50, 0, 3, 0.3)]
    child = AddNode()([g], make_ctx())
    assert not child.hidden_nodes and child.links[0].enabled


def test_add_link_never_duplicates_or_targets_inputs(make_ctx):
    cfg = NEATConfig()
    g, table = connected(3, 2)
    g.links = g.links[:3]
    seen = set()
    for seed in range(200):
        child = AddLink()([g], make_ctx(cfg, seed=seed, innovations=table))
        assert_valid(child, cfg)
        assert len(child.links) in (3, 4)
        seen |= {(lk.source, lk.target) for lk in child.links}
    assert any(s == t for s, t in seen), "Encog allows self-loops"


def test_add_link_reenables_a_disabled_duplicate(make_ctx):
    cfg = NEATConfig(max_tries=50)
    g = minimal_genome(1, 1)  # bias 0, input 1, output 2
    g.links = [LinkGene(7, 1, 2, 0.1, enabled=False), LinkGene(8, 0, 2, 0.1), LinkGene(9, 2, 2, 0.1)]
    for seed in range(50):
        child = AddLink()([g], make_ctx(cfg, seed=seed))
        lk = next(lk for lk in child.links if (lk.source, lk.target) == (1, 2))
        if lk.enabled:
            assert lk.innovation == 7 and len(child.links) == 3
            return
    pytest.fail("the disabled link was never re-enabled")


def test_add_link_without_recurrence_keeps_the_network_acyclic(make_ctx):
    cfg = NEATConfig(allow_recurrent=False, max_tries=20)
    g, table = connected(2, 2)
    for seed in range(30):
        g = AddNode()([g], make_ctx(cfg, seed=seed, innovations=table))
        g = AddLink()([g], make_ctx(cfg, seed=seed + 100, innovations=table))
        assert_valid(g, cfg)
    succ = {}
    for lk in g.enabled_links:
        succ.setdefault(lk.source, set()).add(lk.target)

    def reaches(a, b, seen=()):
        return any(n == b or (n not in seen and reaches(n, b, (*seen, n))) for n in succ.get(a, ()))

    assert not any(reaches(n.id, n.id) for n in g.nodes)


def test_remove_link_respects_minimum_and_drops_orphans(make_ctx):
    cfg = NEATConfig()
    small, _ = connected(1, 2)  # 4 links < 5
    assert len(RemoveLink()([small], make_ctx(cfg)).links) == 4
    g = minimal_genome(3, 1)
    h = NodeGene(9, NodeType.HIDDEN, 9)
    g.nodes.append(h)
    g.links = [LinkGene(i, 1 + i % 3, 4, 0.1) for i in range(3)] + [
        LinkGene(3, 0, 4, 0.1),
        LinkGene(4, 1, 9, 0.2),
    ]
    hits = 0
    for seed in range(40):
        child = RemoveLink()([g], make_ctx(cfg, seed=seed))
        assert len(child.links) == 4
        assert_valid(child, cfg)
        if all(lk.innovation != 4 for lk in child.links):
            assert not child.hidden_nodes  # its only link went, so it did too
            hits += 1
        else:
            assert child.hidden_nodes
    assert hits > 0


def test_crossover_child_is_not_mutated_and_parents_untouched(make_ctx):
    cfg = NEATConfig()
    a, table = connected(3, 2, weight=0.1)
    b, _ = connected(3, 2, innovations=table, weight=-0.1)
    a.fitness, b.fitness = 2.0, 1.0
    child = Crossover()([a, b], make_ctx(cfg, innovations=table))
    assert {lk.weight for lk in child.links} <= {0.1, -0.1}
    assert all(lk.weight == 0.1 for lk in a.links) and all(lk.weight == -0.1 for lk in b.links)


def test_weighted_choice_is_numpys_draw_and_never_picks_a_zero_weight():
    items, weights = ["a", "b", "c", "d"], [0.3, 0.0, 0.5, 0.2]
    ours, numpys = np.random.default_rng(5), np.random.default_rng(5)
    p = np.array(weights) / sum(weights)
    drawn = [weighted_choice(items, weights, ours) for _ in range(500)]
    assert drawn == [items[int(numpys.choice(4, p=p))] for _ in range(500)]
    assert ours.bit_generator.state == numpys.bit_generator.state  # one uniform per draw, as numpy's
    assert "b" not in drawn and set(drawn) == {"a", "c", "d"}
    with pytest.raises(ValueError, match="not all 0"):
        weighted_choice(items, [0.0] * 4, ours)
