"""What an evaluator returns, and the interface every backend (serial, processes, Ray) implements."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from neatm.neat.genome import Genome


@dataclass(frozen=True)
class EpisodeResult:
    """One (genome, run) episode."""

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


@dataclass
class GenerationResult:
    fitness: np.ndarray  # (n_genomes,), mean over runs
    episodes: list[list[EpisodeResult]]  # [genome][run]
    seconds: float = 0.0
    #: Time split of the evaluation (physics, sensing, control, activation, other; see
    #: ``neatm.evaluate.rollout.TIMING_KEYS``), seconds summed over workers.
    timings: dict[str, float] = field(default_factory=dict)


class Evaluator(Protocol):
    def evaluate(self, genomes: list[Genome], generation: int) -> GenerationResult: ...

    def close(self) -> None: ...
