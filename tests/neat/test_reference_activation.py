"""The reference activation against hand-computed Encog cycles."""

import math

import numpy as np
import pytest

from neatm.neat.activation import STEEPENED_SLOPE, activate
from neatm.neat.genome import Genome, LinkGene, NodeGene, NodeType


def sig(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-STEEPENED_SLOPE * x))


def make(links, hidden=0, n_in=1):
    # Encog ids: inputs 0..n_in-1, bias n_in, output n_in+1, hidden from n_in+2.
    nodes = [NodeGene(n_in, NodeType.BIAS, 0)]
    nodes += [NodeGene(k, NodeType.INPUT, k + 1) for k in range(n_in)]
    nodes += [NodeGene(n_in + 1, NodeType.OUTPUT, n_in + 1)]
    nodes += [NodeGene(n_in + 2 + h, NodeType.HIDDEN, 100 + h) for h in range(hidden)]
    return Genome(0, nodes, [LinkGene(i, s, t, w, e) for i, (s, t, w, e) in enumerate(links)])


def test_direct_link_applies_sigmoid_every_cycle():
    g = make([(0, 2, 0.5, True), (1, 2, -0.25, True)])
    out, _ = activate(g, np.array([0.8]))
    assert out[0] == pytest.approx(sig(0.8 * 0.5 - 0.25))


def test_signal_moves_one_link_per_cycle():
    # input -> hidden -> output: after 1 cycle the output still sees hidden's initial 0.
    g = make([(0, 3, 1.0, True), (3, 2, 1.0, True)], hidden=1)
    out1, _ = activate(g, np.array([1.0]), cycles=1)
    assert out1[0] == pytest.approx(sig(0.0))
    out2, _ = activate(g, np.array([1.0]), cycles=2)
    assert out2[0] == pytest.approx(sig(sig(1.0)))


def test_disabled_links_are_ignored_and_unlinked_output_is_half():
    g = make([(0, 2, 1.0, False)])
    out, _ = activate(g, np.array([1.0]))
    assert out[0] == pytest.approx(0.5)


def test_self_loop_and_stateful_carry():
    g = make([(0, 2, 0.3, True), (2, 2, 0.6, True)])
    x = np.array([1.0])
    expected = 0.0
    for _ in range(4):
        expected = sig(0.3 + 0.6 * expected)
    out, state = activate(g, x)
    assert out[0] == pytest.approx(expected)
    # Stateful: the second call starts from the first call's output instead of 0.
    out_b, _ = activate(g, x, state=state)
    carried = expected
    for _ in range(4):
        carried = sig(0.3 + 0.6 * carried)
    assert out_b[0] == pytest.approx(carried)


def test_batch_of_agents_and_wrong_width():
    g = make([(0, 2, 1.0, True)])
    out, _ = activate(g, np.array([[0.0], [1.0]]))
    assert out.shape == (2, 1)
    assert out[1, 0] > out[0, 0]
    with pytest.raises(ValueError, match="1 inputs"):
        activate(g, np.zeros((2, 3)))
