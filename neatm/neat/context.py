"""What an operator is and what it may use (the extension point NEAT-M's operators plug into)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar, runtime_checkable

import numpy as np

from .config import NEATConfig
from .genome import Genome
from .innovation import InnovationTable

T = TypeVar("T")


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


def weighted_choice(items: Sequence[T], weights: Sequence[float], rng: np.random.Generator) -> T:
    """One of ``items``, item i with probability ``weights[i] / sum(weights)``.

    The one draw every operator and reproduction use: one uniform from ``rng``, the same draw (and
    stream use) as ``rng.choice(len(items), p=normalised weights)``; items of weight 0 are never chosen.
    """
    w = np.asarray(weights, dtype=float)
    total = w.sum()
    if len(w) != len(items) or not total > 0:
        raise ValueError(f"need one weight per item, not all 0; got {list(weights)} for {len(items)} items")
    cdf = np.cumsum(w / total)
    cdf /= cdf[-1]
    return items[int(cdf.searchsorted(rng.random(), side="right"))]
