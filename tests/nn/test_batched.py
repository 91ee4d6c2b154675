"""The batched network against the reference activation, genome by genome and agent by agent."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from neatm.neat import (
    AddLink,
    AddNode,
    Crossover,
    Genome,
    InnovationTable,
    LinkGene,
    NEATConfig,
    NodeGene,
    NodeType,
    RemoveLink,
    ReproductionContext,
    WeightMutation,
    activate,
    minimal_genome,
)
from neatm.nn import compile_genomes


class AddInput:
    """What NEAT-M's add-sensor does to the graph, without the sensor: a fresh input node after the last
    input (new id from the innovation table), linked into one output or hidden node."""

    n_parents = 1

    def __call__(self, parents, ctx):
        child = parents[0].copy(ctx.new_genome_id())
        node_id, innovation = ctx.innovations.new_node()
        last_input = max(i for i, n in enumerate(child.nodes) if n.type in (NodeType.BIAS, NodeType.INPUT))
        child.nodes.insert(last_input + 1, NodeGene(node_id, NodeType.INPUT, innovation))
        targets = [n.id for n in child.nodes if n.type in (NodeType.OUTPUT, NodeType.HIDDEN)]
        target = targets[int(ctx.rng.integers(len(targets)))]
        weight = float(ctx.rng.uniform(-1, 1))
        child.links.append(LinkGene(ctx.innovations.link(node_id, target), node_id, target, weight))
        return child


# Structural operators far more often than table 7 has them, so that short lineages reach recurrent
# links, self-loops, disabled (split or crossed-over) links and differing input counts.
OPERATORS = [
    (0.35, AddLink()),
    (0.2, AddNode()),
    (0.05, RemoveLink()),
    (0.2, WeightMutation.from_config(NEATConfig())),
    (0.1, Crossover()),
    (0.1, AddInput()),
]


def population(seed: int, input_counts: list[int], n_outputs: int, steps: int, relabel: bool = False):
    """One lineage per entry of ``input_counts``, each grown by ``steps`` operators drawn from OPERATORS.

    All lineages share one innovation table, as in a run; a crossover takes its second parent from a
    lineage that started from the same minimal genome (or from its own). With ``relabel`` every
    genome's node ids are permuted, so nothing may depend on ids following node order.
    """
    rng = np.random.default_rng(seed)
    config = NEATConfig()
    innovations = InnovationTable(next_node_id=1000, next_innovation=1000)
    ids = iter(range(10**6))
    ctx = ReproductionContext(rng, innovations, config, 0, lambda: next(ids))
    genomes = [minimal_genome(n, n_outputs) for n in input_counts]
    p = np.array([q for q, _ in OPERATORS])
    for _ in range(steps):
        for i, genome in enumerate(genomes):
            _, op = OPERATORS[int(rng.choice(len(OPERATORS), p=p / p.sum()))]
            if op.n_parents == 2:
                mates = [g for g, n in zip(genomes, input_counts, strict=True) if n == input_counts[i]]
                mate = mates[int(rng.integers(len(mates)))]
                genome.fitness, mate.fitness = rng.random(), rng.random()
                genomes[i] = op([genome, mate], ctx)
            else:
                genomes[i] = op([genome], ctx)
    if relabel:
        genomes = [relabelled(g, rng) for g in genomes]
    return genomes


def relabelled(genome: Genome, rng: np.random.Generator) -> Genome:
    new_id = dict(
        zip([n.id for n in genome.nodes], rng.permutation(5000)[: len(genome.nodes)].tolist(), strict=True)
    )
    out = genome.copy()
    for n in out.nodes:
        n.id = new_id[n.id]
    for lk in out.links:
        lk.source, lk.target = new_id[lk.source], new_id[lk.target]
    return out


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
        "relabel": st.booleans(),
        "agents": st.integers(1, 5),
        "cycles": st.integers(1, 6),
    }
)


@settings(max_examples=100, deadline=None)
@given(shape=population_shapes)
def test_batched_equals_reference(shape):
    genomes = population(
        shape["seed"], shape["input_counts"], shape["n_outputs"], shape["steps"], shape["relabel"]
    )
    x = batch_inputs(np.random.default_rng(shape["seed"] + 1), genomes, shape["agents"])
    net = compile_genomes(genomes, cycles=shape["cycles"])
    expected, _ = reference(genomes, x, shape["cycles"])
    out = net.activate(x)
    assert out.dtype == torch.float32
    assert out.shape == (len(genomes), shape["agents"], shape["n_outputs"])
    np.testing.assert_allclose(out.numpy(), expected, rtol=0, atol=1e-5)


@settings(max_examples=50, deadline=None)
@given(shape=population_shapes)
def test_stateful_carries_state_like_the_reference(shape):
    genomes = population(
        shape["seed"], shape["input_counts"], shape["n_outputs"], shape["steps"], shape["relabel"]
    )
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


@settings(max_examples=50, deadline=None)
@given(shape=population_shapes, stateful=st.booleans())
def test_the_control_loop_form_gives_activate_bit_for_bit(shape, stateful):
    """activate_into (numpy in, numpy out, buffers kept) is what the evaluator calls every step."""
    genomes = population(
        shape["seed"], shape["input_counts"], shape["n_outputs"], shape["steps"], shape["relabel"]
    )
    rng = np.random.default_rng(shape["seed"] + 1)
    loop = compile_genomes(genomes, cycles=shape["cycles"], stateful=stateful)
    plain = compile_genomes(genomes, cycles=shape["cycles"], stateful=stateful)
    out = np.empty((len(genomes), shape["agents"], shape["n_outputs"]), dtype=np.float32)
    for _ in range(3):
        x = batch_inputs(rng, genomes, shape["agents"])
        loop.activate_into(x, out)
        assert np.array_equal(out, plain.activate(x).numpy())


@pytest.mark.parametrize(
    ("stateful", "dtype"), [(False, torch.float32), (True, torch.float32), (True, torch.float64)]
)
def test_an_agents_outputs_do_not_depend_on_the_batch(stateful, dtype):
    """An agent's outputs are a function of its own inputs and state alone: alone, at any place in a
    batch, in a batch of any width, by activate and by activate_into (float64: its torch path). Otherwise
    a replay of one world drifts from the episode it was scored on beside others (neatm.nn.batched,
    "Agent padding")."""
    genomes = population(31, [6, 9, 4], 2, 60)
    rng = np.random.default_rng(3)
    steps = [batch_inputs(rng, genomes, 100) * np.float32(8.0) for _ in range(3)]
    whole = compile_genomes(genomes, stateful=stateful, dtype=dtype)
    expected = [whole.activate(x).numpy() for x in steps]
    for agents in (slice(0, 20), slice(80, 100), slice(96, 100), slice(99, 100), slice(7, 40)):
        plain, loop = (compile_genomes(genomes, stateful=stateful, dtype=dtype) for _ in range(2))
        for x, want in zip(steps, expected, strict=True):
            part = x[:, agents]
            out = np.empty((len(genomes), part.shape[1], 2), dtype=want.dtype)
            loop.activate_into(part, out)
            for got in (plain.activate(part).numpy(), out):
                assert np.array_equal(got, want[:, agents]) and got.tobytes() == want[:, agents].tobytes(), (
                    agents
                )


def test_buffers_follow_the_agent_count():
    genomes = population(11, [3, 4], 2, 30)
    rng = np.random.default_rng(5)
    net = compile_genomes(genomes)
    for agents in (4, 7, 4):
        x = batch_inputs(rng, genomes, agents)
        out = np.empty((2, agents, 2), dtype=np.float32)
        net.activate_into(x, out)
        assert np.array_equal(out, compile_genomes(genomes).activate(x).numpy())
    with pytest.raises(ValueError, match="out must be shaped"):
        net.activate_into(x, np.empty((2, agents + 1, 2), dtype=np.float32))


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
    with pytest.raises(ValueError, match="dtype"):
        compile_genomes([chain(1)], dtype=torch.int32)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_cuda_matches_cpu():
    genomes = population(13, [3, 5, 2], 2, 30)
    x = batch_inputs(np.random.default_rng(4), genomes, 6)
    cpu = compile_genomes(genomes).activate(x)
    gpu = compile_genomes(genomes, device="cuda").activate(x)
    assert gpu.device.type == "cuda"
    np.testing.assert_allclose(gpu.cpu().numpy(), cpu.numpy(), rtol=0, atol=1e-5)
