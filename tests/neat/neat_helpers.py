"""Helpers shared by the NEAT core tests (a plain module: conftest names clash across test folders)."""

from __future__ import annotations

from neatm.neat import Genome, NEATConfig, NodeType
from neatm.neat.serialization import check_genome


def assert_valid(genome: Genome, config: NEATConfig) -> None:
    """The invariants every operator keeps."""
    check_genome(genome)  # single bias first, known link ends, sorted distinct innovations
    pairs = [(lk.source, lk.target) for lk in genome.links]
    assert len(pairs) == len(set(pairs)), "duplicate link"
    types = {nd.id: nd.type for nd in genome.nodes}
    for lk in genome.links:
        assert types[lk.target] not in (NodeType.BIAS, NodeType.INPUT), "link into the bias or an input"
        assert -config.weight_range <= lk.weight <= config.weight_range
    order = [int(nd.type) for nd in genome.nodes]
    assert order == sorted(order), "node order must be bias, inputs, outputs, hidden"


class Ids:
    def __init__(self) -> None:
        self.next = 1000

    def __call__(self) -> int:
        self.next += 1
        return self.next
