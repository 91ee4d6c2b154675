"""What an operator is and what it may use (the extension point NEAT-M's operators plug into)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .config import NEATConfig
from .genome import Genome
from .innovation import InnovationTable


@dataclass
class ReproductionContext:
    """What an operator may use: the evolution RNG, the run-wide innovation table, the config."""

    rng: np.random.Generator
    innovations: InnovationTable
    config: NEATConfig
    generation: int
    new_genome_id: Callable[[], int]


@runtime_checkable
class Operator(Protocol):
    n_parents: int

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome: ...
