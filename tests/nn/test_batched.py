"""The batched network against the reference activation, genome by genome and agent by agent."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from neatm.neat.activation import activate
from neatm.neat.genome import Genome, LinkGene, NodeGene, NodeType
from neatm.nn import compile_genomes


def grow_genome(
    rng: np.random.Generator, genome_id: int, n_inputs: int, n_outputs: int, steps: int
) -> Genome:
    """A random genome grown by NEAT-like structural steps.

    Node ids are a shuffled range (the compiler must use ids, not positions); steps add links anywhere
    (recurrent links, self-loops, duplicates, now and then into an input, which Encog ignores), split
    links as add-node does, toggle links on and off, perturb weights and insert NEAT-M style inputs after
    the last input.
    """
    ids = iter(rng.permutation(1000))
    innovations = iter(range(10**6))

    def node(kind: NodeType) -> NodeGene:
        return NodeGene(int(next(ids)), kind, next(innovations))

    bias = node(NodeType.BIAS)
    inputs = [node(NodeType.INPUT) for _ in range(n_inputs)]
    outputs = [node(NodeType.OUTPUT) for _ in range(n_outputs)]
    hidden: list[NodeGene] = []
    links: list[LinkGene] = []

    def add_link(source: NodeGene, target: NodeGene, weight: float) -> None:
        links.append(LinkGene(next(innovations), source.id, target.id, weight))

    for source in [bias, *inputs]:
        for target in outputs:
            if rng.random() < 0.5:
                add_link(source, target, rng.uniform(-1, 1))
    for _ in range(steps):
        op = rng.random()
        everyone = [bias, *inputs, *outputs, *hidden]
        if op < 0.4:
            targets = [*outputs, *hidden] if rng.random() < 0.95 else inputs
            if targets:
                add_link(
                    everyone[rng.integers(len(everyone))],
                    targets[rng.integers(len(targets))],
                    rng.uniform(-1, 1),
                )
        elif op < 0.6:
            enabled = [lk for lk in links if lk.enabled]
            if enabled:
                old = enabled[rng.integers(len(enabled))]
                old.enabled = False
                new = node(NodeType.HIDDEN)
                hidden.append(new)
                links.append(LinkGene(next(innovations), old.source, new.id, old.weight))
                links.append(LinkGene(next(innovations), new.id, old.target, 1.0))
        elif op < 0.75:
            if links:
                lk = links[rng.integers(len(links))]
                lk.enabled = not lk.enabled
        elif op < 0.9:
            if links:
                lk = links[rng.integers(len(links))]
                lk.weight = float(np.clip(lk.weight + rng.normal(0, 0.5), -1, 1))
        else:
            sensor = node(NodeType.INPUT)
            inputs.append(sensor)
            add_link(sensor, outputs[rng.integers(n_outputs)], rng.uniform(-1, 1))
    return Genome(genome_id, [bias, *inputs, *outputs, *hidden], links)


def population(seed: int, input_counts: list[int], n_outputs: int, steps: int) -> list[Genome]:
    rng = np.random.default_rng(seed)
    return [grow_genome(rng, i, n, n_outputs, steps) for i, n in enumerate(input_counts)]


def batch_inputs(rng: np.random.Generator, genomes: list[Genome], agents: int) -> np.ndarray:
    """Random inputs (G, A, max_inputs) with NaN in every column a genome does not have."""
    width = max(g.n_inputs for g in genomes)
    x = rng.uniform(-1, 1, (len(genomes), agents, width)).astype(np.float32)
    for gi, genome in enumerate(genomes):
        x[gi, :, genome.n_inputs :] = np.nan
    return x


def reference(genomes, x, cycles, states=None):
    """Reference outputs (G, A, O) and post-activation states, one genome at a time."""
    outs, new_states = [], []
    for gi, genome in enumerate(genomes):
        state = None if states is None else states[gi]
        out, state = activate(genome, x[gi, :, : genome.n_inputs], cycles=cycles, state=state)
        outs.append(out)
        new_states.append(state)
    return np.stack(outs), new_states


population_shapes = st.fixed_dictionaries(
    {
        "seed": st.integers(0, 2**32 - 1),
        "input_counts": st.lists(st.integers(0, 6), min_size=1, max_size=6),
        "n_outputs": st.integers(1, 3),
        "steps": st.integers(0, 40),
        "agents": st.integers(1, 5),
        "cycles": st.integers(1, 6),
    }
)


@settings(max_examples=200, deadline=None)
@given(shape=population_shapes)
def test_batched_equals_reference(shape):
    genomes = population(shape["seed"], shape["input_counts"], shape["n_outputs"], shape["steps"])
    x = batch_inputs(np.random.default_rng(shape["seed"] + 1), genomes, shape["agents"])
    net = compile_genomes(genomes, cycles=shape["cycles"])
    expected, _ = reference(genomes, x, shape["cycles"])
    out = net.activate(x)
    assert out.dtype == torch.float32
    assert out.shape == (len(genomes), shape["agents"], shape["n_outputs"])
    np.testing.assert_allclose(out.numpy(), expected, rtol=0, atol=1e-5)


@settings(max_examples=100, deadline=None)
@given(shape=population_shapes)
def test_stateful_carries_state_like_the_reference(shape):
    genomes = population(shape["seed"], shape["input_counts"], shape["n_outputs"], shape["steps"])
    rng = np.random.default_rng(shape["seed"] + 1)
    net = compile_genomes(genomes, cycles=shape["cycles"], stateful=True)
    states = None
    for _ in range(3):
        x = batch_inputs(rng, genomes, shape["agents"])
        expected, states = reference(genomes, x, shape["cycles"], states)
        np.testing.assert_allclose(net.activate(x).numpy(), expected, rtol=0, atol=1e-5)
    net.reset()
    x = batch_inputs(rng, genomes, shape["agents"])
    expected, _ = reference(genomes, x, shape["cycles"])
    np.testing.assert_allclose(net.activate(x).numpy(), expected, rtol=0, atol=1e-5)


def test_stateless_calls_do_not_remember():
    genomes = population(3, [4, 2, 5], 2, 30)
    x = batch_inputs(np.random.default_rng(0), genomes, 4)
    net = compile_genomes(genomes)
    first = net.activate(x)
    net.activate(np.zeros_like(x))
    assert torch.equal(net.activate(x), first)


def test_float64_matches_reference_to_rounding():
    genomes = population(5, [3, 6, 1, 4], 2, 40)
    x = batch_inputs(np.random.default_rng(1), genomes, 7)
    out = compile_genomes(genomes, dtype=torch.float64).activate(x)
    assert out.dtype == torch.float64
    np.testing.assert_allclose(out.numpy(), reference(genomes, x, 4)[0], rtol=0, atol=1e-12)


def test_accepts_torch_inputs_and_extra_columns():
    genomes = population(7, [2, 3], 1, 20)
    x = batch_inputs(np.random.default_rng(2), genomes, 3)
    wider = np.concatenate([x, np.full((2, 3, 4), np.nan, dtype=np.float32)], axis=2)
    net = compile_genomes(genomes)
    assert torch.equal(net.activate(torch.from_numpy(wider)), net.activate(x))


def chain(n_hidden: int, loop: bool = False) -> Genome:
    """input -> h1 -> ... -> h_n -> output, optionally with a self-loop on the output."""
    nodes = [NodeGene(0, NodeType.BIAS, 0), NodeGene(1, NodeType.INPUT, 1), NodeGene(2, NodeType.OUTPUT, 2)]
    nodes += [NodeGene(3 + i, NodeType.HIDDEN, 3 + i) for i in range(n_hidden)]
    path = [1, *range(3, 3 + n_hidden), 2]
    links = [LinkGene(i, s, t, 0.9 - 0.3 * i) for i, (s, t) in enumerate(pairwise(path))]
    if loop:
        links.append(LinkGene(len(links), 2, 2, -0.5))
    return Genome(n_hidden, nodes, links)


@pytest.mark.parametrize(
    ("genomes", "passes"),
    [
        ([chain(0)], 1),  # no link between active nodes: one pass
        ([chain(2), chain(0)], 3),  # the longest chain of active nodes decides
        ([chain(6)], 4),  # deeper than the cycles: all 4, outputs still stale as Encog's are
        ([chain(1), chain(0, loop=True)], 4),  # one recurrent genome: all cycles
    ],
)
def test_feed_forward_batches_run_fewer_passes_with_the_same_result(genomes, passes):
    net = compile_genomes(genomes, cycles=4)
    assert net.passes == passes
    x = batch_inputs(np.random.default_rng(3), genomes, 5)
    np.testing.assert_allclose(net.activate(x).numpy(), reference(genomes, x, 4)[0], rtol=0, atol=1e-6)


def test_disabled_links_and_links_into_inputs_are_left_out():
    genome = chain(1)
    genome.links[0].enabled = False  # input -> hidden
    genome.links.append(LinkGene(9, 2, 1, 1.0))  # output -> input: no effect in Encog
    net = compile_genomes([genome])
    assert net.n_links == 1
    out = net.activate(np.ones((1, 2, 1), dtype=np.float32))
    np.testing.assert_allclose(out.numpy(), reference([genome], np.ones((1, 2, 1)), 4)[0], atol=1e-6)


def test_size_follows_nodes_and_links_not_the_largest_genome():
    big = chain(300)
    small = [chain(1) for _ in range(99)]
    net = compile_genomes([big, *small])
    assert net.n_nodes == (1 + 300) + 99 * (1 + 1)
    assert net.n_links == 301 + 99 * 2


def test_bad_input_is_refused_before_any_work():
    net = compile_genomes([chain(1), chain(2)])
    for bad in [np.zeros((2, 4)), np.zeros((3, 4, 1)), np.zeros((2, 4, 0))]:
        with pytest.raises(ValueError, match="inputs must be shaped"):
            net.activate(bad)


def test_stateful_refuses_a_different_agent_count_until_reset():
    net = compile_genomes([chain(2, loop=True)], stateful=True)
    net.activate(np.zeros((1, 3, 1)))
    with pytest.raises(ValueError, match="reset"):
        net.activate(np.zeros((1, 4, 1)))
    net.reset()
    assert net.activate(np.zeros((1, 4, 1))).shape == (1, 4, 1)


def test_bad_genomes_are_refused():
    with pytest.raises(ValueError, match="at least one genome"):
        compile_genomes([])
    with pytest.raises(ValueError, match="same number of outputs"):
        compile_genomes(population(1, [2], 1, 0) + population(2, [2], 2, 0))
    dangling = chain(1)
    dangling.links.append(LinkGene(9, 1, 77, 0.5))
    with pytest.raises(ValueError, match="names a node"):
        compile_genomes([dangling])
    no_bias = chain(1)
    no_bias.nodes = no_bias.nodes[1:]
    with pytest.raises(ValueError, match="bias"):
        compile_genomes([no_bias])
    with pytest.raises(ValueError, match="cycles"):
        compile_genomes([chain(1)], cycles=0)
