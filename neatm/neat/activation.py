"""Reference activation of one genome with Encog's semantics (docs/encog-semantics.md, section 2).

Slow on purpose and easy to read: it is the ground truth the batched activation in ``neatm.nn`` is
tested against. Each call: clear the state, post[bias] = 1, post[inputs] = x, then ``cycles`` times
(synchronous): pre[to] += post[from] * w over enabled links, post[j] = act(pre[j]) for every output and
hidden node j, pre[j] = 0. Returns the outputs' post values.
"""

from __future__ import annotations

import numpy as np

from .genome import Genome, NodeType

#: Stanley's slope for the steepened sigmoid; the report uses it (section 4.2.2, figure 13).
STEEPENED_SLOPE = 4.924273


def steepened_sigmoid(x: np.ndarray, slope: float = STEEPENED_SLOPE) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-slope * x))


def activate(
    genome: Genome,
    inputs: np.ndarray,
    cycles: int = 4,
    slope: float = STEEPENED_SLOPE,
    state: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Activate ``genome`` on ``inputs`` shaped (n_inputs,) or (agents, n_inputs).

    ``state`` is the post-activation vector (agents, n_nodes) from a previous call, in ``genome.nodes``
    order; pass it to carry recurrent memory across calls (stateful mode), or None for Encog's reset per
    call. Returns (outputs shaped like the inputs' leading axes + (n_outputs,), new state).
    """
    x = np.asarray(inputs, dtype=np.float64)
    single = x.ndim == 1
    if single:
        x = x[None, :]
    n_in = genome.n_inputs
    if x.shape[1] != n_in:
        raise ValueError(f"genome {genome.id} has {n_in} inputs, got input vectors of length {x.shape[1]}")
    index = {n.id: i for i, n in enumerate(genome.nodes)}
    types = np.array([int(n.type) for n in genome.nodes])
    input_idx = np.flatnonzero(types == NodeType.INPUT)
    bias_idx = np.flatnonzero(types == NodeType.BIAS)
    active_idx = np.flatnonzero((types == NodeType.OUTPUT) | (types == NodeType.HIDDEN))
    output_idx = np.flatnonzero(types == NodeType.OUTPUT)
    links = [(index[lk.source], index[lk.target], lk.weight) for lk in genome.links if lk.enabled]
    links.sort(key=lambda t: (t[0], t[1]))  # Encog's phenotype order; only affects summation order

    agents = x.shape[0]
    post = np.zeros((agents, len(genome.nodes))) if state is None else np.array(state, dtype=np.float64)
    post[:, bias_idx] = 1.0
    post[:, input_idx] = x
    for _ in range(cycles):
        pre = np.zeros_like(post)
        for src, dst, w in links:
            pre[:, dst] += post[:, src] * w
        post[:, active_idx] = steepened_sigmoid(pre[:, active_idx], slope)
    out = post[:, output_idx]
    return (out[0] if single else out), post
