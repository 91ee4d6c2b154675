"""The run-wide innovation table: the same structural change always gets the same numbers.

Node ids and innovation numbers come from two counters. Link innovations are keyed by (source, target)
and splits by the split link's (source, target), so the same split anywhere in the run gives the same
hidden node id and the same three innovation numbers (Encog, docs/encog-semantics.md section 1). Unlike
Encog, initial links are registered here too (a decision of this project, same section).
"""

from __future__ import annotations

from typing import Any

from .genome import Genome


class InnovationTable:
    def __init__(self, next_node_id: int = 0, next_innovation: int = 0) -> None:
        self.next_node_id = int(next_node_id)
        self.next_innovation = int(next_innovation)
        self._links: dict[tuple[int, int], int] = {}
        self._splits: dict[tuple[int, int], tuple[int, int, int, int]] = {}

    @classmethod
    def for_genome(cls, genome: Genome) -> InnovationTable:
        """A table whose counters start above every node id and innovation number of ``genome``.

        Its links are registered, so an initial link re-created later keeps its number.
        """
        table = cls()
        table.reserve(genome)
        for lk in genome.links:
            table._links.setdefault((lk.source, lk.target), lk.innovation)
        return table

    def reserve(self, genome: Genome) -> None:
        """Move the counters past the ids and innovations ``genome`` already uses."""
        numbers = [n.innovation for n in genome.nodes] + [lk.innovation for lk in genome.links]
        self.next_node_id = max([self.next_node_id] + [n.id + 1 for n in genome.nodes])
        self.next_innovation = max([self.next_innovation] + [i + 1 for i in numbers])

    def _take_innovation(self) -> int:
        self.next_innovation += 1
        return self.next_innovation - 1

    def link(self, source: int, target: int) -> int:
        """The innovation number of the link source -> target (created on first use)."""
        key = (int(source), int(target))
        if key not in self._links:
            self._links[key] = self._take_innovation()
        return self._links[key]

    def split(self, source: int, target: int) -> tuple[int, int, int, int]:
        """Splitting source -> target: (node_id, node_innovation, in_link_innovation, out_link_innovation)."""
        key = (int(source), int(target))
        if key not in self._splits:
            node_id, node_innovation = self.new_node()
            self._splits[key] = (
                node_id,
                node_innovation,
                self.link(source, node_id),
                self.link(node_id, target),
            )
        return self._splits[key]

    def new_node(self) -> tuple[int, int]:
        """(node_id, innovation) of a fresh node that no split made (a NEAT-M sensor input, say)."""
        self.next_node_id += 1
        return self.next_node_id - 1, self._take_innovation()

    def clear(self) -> None:
        """Forget the keys but keep counting (Stanley's per-generation innovation list)."""
        self._links.clear()
        self._splits.clear()

    def to_dict(self) -> dict[str, Any]:
        return {
            "next_node_id": self.next_node_id,
            "next_innovation": self.next_innovation,
            "links": [[s, t, i] for (s, t), i in self._links.items()],
            "splits": [[s, t, *ids] for (s, t), ids in self._splits.items()],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> InnovationTable:
        table = cls(data["next_node_id"], data["next_innovation"])
        for s, t, i in data["links"]:
            table._links[(int(s), int(t))] = int(i)
        for s, t, *ids in data["splits"]:
            if len(ids) != 4:
                raise ValueError(f"innovation split entry needs 6 numbers, got {[s, t, *ids]}")
            table._splits[(int(s), int(t))] = tuple(int(i) for i in ids)  # type: ignore[assignment]
        return table
