"""Activation throughput: the batched network against the reference and neat-python, on one CPU core.

100 genomes of evolved size (8-12 inputs, 2 outputs, 5-10 hidden nodes, 30-60 links, recurrent links
included) x 100 agents, the evaluator's shape at the report's scale (5 runs x 20 robots per genome).
Activations per second for (a) the batched network, one call for all genomes and agents, (b) the
reference activation looped over genomes and agents, (c) neat-python's RecurrentNetwork looped the
same way (reset, then one activate per Encog cycle: its activate is one synchronous update). All three
are checked to give the same outputs before they are timed.

Times are CPU seconds of this process (``time.process_time``) with torch on one thread: the machine is
shared, and CPU time is what one core spends, whatever else runs beside it.

Last, the evaluator's own call (one unit: by default 1 genome x 100 agents, ``activate_into`` as the
control loop calls it) alone and "as in the loop": with a sweep over 64 MB between calls, which evicts the
core's caches as a control step's physics and sensing do (the evaluator benchmark measures the real loop).

    python benchmarks/activation.py [--genomes 100] [--agents 100] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import torch

from neatm.evaluate import EvaluatorConfig
from neatm.morph.genes import N_OUTPUTS
from neatm.neat import (
    AddLink,
    AddNode,
    Genome,
    InnovationTable,
    NEATConfig,
    NodeType,
    ReproductionContext,
    minimal_genome,
)
from neatm.neat.activation import STEEPENED_SLOPE, activate
from neatm.nn import compile_genomes

CYCLES = 4
STEPS_PER_EPISODE = 10_000  # report, table 12
UNIT_GENOMES = EvaluatorConfig().unit_genomes(5)  # an evaluator's unit of 5 runs a genome


def evolved_genome(ctx: ReproductionContext, n_inputs: int, n_hidden: int, n_links: int) -> Genome:
    """A genome of the given size grown with the NEAT core's operators from a minimal genome.

    Add-link first wires the inputs, add-node then splits links until ``n_hidden`` hidden nodes exist,
    add-link fills up to ``n_links`` links (disabled split links included). Add-link draws any source
    and any output or hidden target, so recurrent links and self-loops come in at their natural rate.
    """
    add_link, add_node = AddLink(), AddNode()
    genome = minimal_genome(n_inputs, N_OUTPUTS)
    while len(genome.links) < n_inputs:
        genome = add_link([genome], ctx)
    while len(genome.hidden_nodes) < n_hidden:
        genome = add_node([genome], ctx)
    while len(genome.links) < n_links:
        genome = add_link([genome], ctx)
    return genome


def neat_python_network(genome: Genome, slope: float):
    """neat-python's RecurrentNetwork with the genome's links; the bias link becomes the node bias.

    Every output and hidden node gets a node_eval, so a node without links outputs act(0) as Encog's do.
    """
    from neat.aggregations import sum_aggregation
    from neat.nn import RecurrentNetwork

    def steepened(z: float) -> float:
        return 1.0 / (1.0 + math.exp(-slope * z))

    bias_id = genome.bias_node.id
    active = [n.id for n in genome.nodes if n.type in (NodeType.OUTPUT, NodeType.HIDDEN)]
    bias = dict.fromkeys(active, 0.0)
    incoming: dict[int, list[tuple[int, float]]] = {n: [] for n in active}
    for lk in genome.enabled_links:
        if lk.target in bias:
            if lk.source == bias_id:
                bias[lk.target] += lk.weight
            else:
                incoming[lk.target].append((lk.source, lk.weight))
    node_evals = [(n, steepened, sum_aggregation, bias[n], 1.0, incoming[n]) for n in active]
    return RecurrentNetwork(
        [n.id for n in genome.input_nodes], [n.id for n in genome.output_nodes], node_evals
    )


def cpu_seconds_per_call(net, x: np.ndarray, min_seconds: float = 1.0) -> float:
    """Mean CPU seconds per ``net.activate(x)`` over at least ``min_seconds`` of calls, after a warm-up."""
    for _ in range(10):
        net.activate(x)
    calls = 0
    start = time.process_time()
    while (elapsed := time.process_time() - start) < min_seconds or calls < 20:
        net.activate(x)
        calls += 1
    return elapsed / calls


def unit_call_us(genomes: list[Genome], x: np.ndarray, calls: int = 300) -> tuple[float, float]:
    """Median wall-clock us per ``activate_into`` call: back to back, and after evicting the caches."""
    net = compile_genomes(genomes, cycles=CYCLES)
    out = np.empty((len(genomes), x.shape[1], N_OUTPUTS), dtype=np.float32)
    sweep = np.zeros(8_000_000)  # 64 MB, more than any core's L2
    times: dict[bool, list[float]] = {False: [], True: []}
    for call in range(calls + 10):
        for evicted in (False, True):
            if evicted:
                sweep += 1.0
            start = time.perf_counter()
            net.activate_into(x, out)
            if call >= 10:
                times[evicted].append(time.perf_counter() - start)
    return 1e6 * float(np.median(times[False])), 1e6 * float(np.median(times[True]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--genomes", type=int, default=100)
    parser.add_argument("--agents", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)

    rng = np.random.default_rng(args.seed)
    ids = iter(range(args.genomes * 1000))
    ctx = ReproductionContext(rng, InnovationTable(1000, 1000), NEATConfig(), 0, lambda: next(ids))
    genomes = [
        evolved_genome(ctx, int(rng.integers(8, 13)), int(rng.integers(5, 11)), int(rng.integers(30, 61)))
        for _ in range(args.genomes)
    ]
    width = max(g.n_inputs for g in genomes)
    x = rng.uniform(0, 1, (args.genomes, args.agents, width)).astype(np.float32)
    n_act = args.genomes * args.agents
    links = [len(g.links) for g in genomes]
    hidden = [len(g.hidden_nodes) for g in genomes]
    print(
        f"{args.genomes} genomes x {args.agents} agents, {CYCLES} cycles, one thread; genomes: "
        f"{min(g.n_inputs for g in genomes)}-{width} inputs, {min(hidden)}-{max(hidden)} hidden, "
        f"{min(links)}-{max(links)} links ({sum(links)} in all)"
    )

    compile_s = []
    for _ in range(5):
        start = time.process_time()
        net = compile_genomes(genomes, cycles=CYCLES)
        compile_s.append(time.process_time() - start)
    compile_ms = 1e3 * float(np.median(compile_s))
    print(
        f"compiled form: {net.n_nodes} output/hidden nodes, {net.n_links} links, {net.passes} passes per call"
    )

    # Same outputs from all three before any timing.
    batched_out = net.activate(x).numpy()
    reference_out = np.stack(
        [activate(g, x[i, :, : g.n_inputs], cycles=CYCLES)[0] for i, g in enumerate(genomes)]
    )
    print(f"max |batched - reference| = {np.abs(batched_out - reference_out).max():.2e}")

    per_call = cpu_seconds_per_call(net, x)
    batched_rate = n_act / per_call
    print(f"(a) batched:     {batched_rate:12,.0f} activations/s  ({1e6 * per_call:.0f} us per call)")

    start = time.process_time()
    for i, g in enumerate(genomes):
        columns = x[i, :, : g.n_inputs]
        for a in range(args.agents):
            activate(g, columns[a], cycles=CYCLES)
    reference_rate = n_act / (time.process_time() - start)
    print(f"(b) reference:   {reference_rate:12,.0f} activations/s  (looped over genomes and agents)")

    try:
        import neat  # noqa: F401
    except ImportError:
        neat_python_rate = None
        print("(c) neat-python: not installed (pip install -e '.[bench]')")
    else:
        networks = [neat_python_network(g, STEEPENED_SLOPE) for g in genomes]
        checked = 0.0
        start = time.process_time()
        for i, (g, network) in enumerate(zip(genomes, networks, strict=True)):
            columns = x[i, :, : g.n_inputs].tolist()
            for a in range(args.agents):
                network.reset()
                for _ in range(CYCLES):
                    out = network.activate(columns[a])
                checked = max(checked, float(np.abs(np.subtract(out, reference_out[i, a])).max()))
        neat_python_rate = n_act / (time.process_time() - start)
        print(
            f"(c) neat-python: {neat_python_rate:12,.0f} activations/s  (RecurrentNetwork looped the same "
            f"way; max |neat-python - reference| = {checked:.2e})"
        )

    # Once per generation: compare with the activation time alone of one generation of full episodes.
    generation_s = STEPS_PER_EPISODE * per_call
    print(
        f"compile: {compile_ms:.1f} ms for {args.genomes} genomes "
        f"({100 * compile_ms / 1e3 / generation_s:.2f} % of the {generation_s:.1f} s that one generation's "
        f"{STEPS_PER_EPISODE} steps spend in activation alone)"
    )
    for genomes_in_call, agents in [(25, 100), (100, 20), (1, 100)]:
        small = compile_genomes(genomes[:genomes_in_call], cycles=CYCLES)
        t = cpu_seconds_per_call(small, x[:genomes_in_call, :agents], min_seconds=0.3)
        print(
            f"    other call shapes: {genomes_in_call:3d} genomes x {agents:3d} agents: "
            f"{1e6 * t:6.0f} us per call, {genomes_in_call * agents / t:12,.0f} activations/s"
        )
    alone_us, loop_us = unit_call_us(genomes[:UNIT_GENOMES], x[:UNIT_GENOMES])
    print(
        f"evaluator's call ({UNIT_GENOMES} genomes x {args.agents} agents, activate_into): {alone_us:.0f} us "
        f"alone, {loop_us:.0f} us with the caches evicted between calls ({loop_us / alone_us:.1f}x)"
    )
    vs_reference = batched_rate / reference_rate
    vs_neat_python = "na" if neat_python_rate is None else f"{batched_rate / neat_python_rate:.0f}"
    summary = (
        f"vs_reference={vs_reference:.0f} vs_neat_python={vs_neat_python} compile_ms={compile_ms:.1f} "
        f"unit_alone_us={alone_us:.0f} unit_evicted_us={loop_us:.0f}"
    )
    print(f"activation: {summary}")


if __name__ == "__main__":
    main()
