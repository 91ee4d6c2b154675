"""What one episode of the foraging world returns (``WorldBatch.results()``), owned by the world."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EpisodeResult:
    """One world's episode: equation 5's fitness and what went into it."""

    fitness: float
    value_collected: float
    value_total: float
    steps: int
    #: For each resource collected at the end of the episode: robots attached when it was collected.
    collected_by: tuple[int, ...] = ()
    #: Value of the collected resources that were moved by 2 or more robots.
    value_cooperative: float = 0.0
    #: Why the episode was ended early (e.g. non-finite physics), None when it ran normally.
    failure: str | None = None
