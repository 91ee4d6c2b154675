"""What an evaluator returns (its episodes are the world's ``EpisodeResult``), and the interface every
backend (serial, processes, Ray) implements."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from neatm.neat.genome import Genome
from neatm.sim import EpisodeResult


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

    def evaluate_heldout(self, genomes: list[Genome]) -> GenerationResult: ...

    def close(self) -> None: ...
