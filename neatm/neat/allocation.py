"""Offspring allocation: how many children each species gets, as a pure function of its inputs.

Encog's OriginalNEATSpeciation steps E-F (the share-proportional counts, Java-rounded; the best
species' minimum of one; stagnant species dropped; the total levelled off to the population size), kept
apart from speciation as neat-python's ``compute_spawn`` and SharpNEAT's ``SpeciesAllocationCalcs`` are,
so it can be tested on its own. Speciation gives it each species' share and writes the counts back.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

#: Shares summing to less than this count as all zero: every species then gets an equal count.
ZERO_TOTAL = 1e-13


def java_round(x: float) -> int:
    """Java's Math.round (half up); Python's round() is half to even."""
    return int(math.floor(x + 0.5))


def allocate_offspring(
    shares: Sequence[float],
    leader_fitness: Sequence[float],
    best: int | None,
    droppable: Sequence[bool],
    population_size: int,
) -> list[int]:
    """Offspring per species (0: the species dies out); the counts always sum to ``population_size``.

    ``shares`` are the species' shares (mean fitness, any stagnation penalty applied), ``leader_fitness``
    their leaders' fitness (the species with the fittest leader takes what rounding leaves over or
    short; ties go to the earlier species), ``best`` the index of the species holding the best genome
    (it gets at least one before levelling), ``droppable`` whether a species is stagnant and to be
    dropped. When no species keeps a count, the one with the largest share gets them all.
    """
    n = len(shares)
    if not (n == len(leader_fitness) == len(droppable)) or n == 0:
        raise ValueError(
            f"need one share, leader fitness and droppable flag per species (at least one), got {n}, "
            f"{len(leader_fitness)} and {len(droppable)}"
        )
    if population_size < 1:
        raise ValueError(f"population_size must be >= 1, got {population_size}")
    total = sum(shares)
    counts = [0] * n
    kept: list[int] = []
    for i in range(n):
        if total < ZERO_TOTAL:
            counts[i] = java_round(population_size / n)
            kept.append(i)
            continue
        count = java_round(shares[i] / total * population_size)
        if i == best and count == 0:
            count = 1
        if count == 0 or droppable[i]:
            continue
        counts[i] = count
        kept.append(i)
    if not kept:  # Encog refuses to remove the last species
        kept = [max(range(n), key=lambda i: shares[i])]
    kept.sort(key=lambda i: -leader_fitness[i])
    first = kept[0]
    counts[first] = max(counts[first], 1)
    diff = population_size - sum(counts)
    for i in reversed(kept[1:]):  # too many: take them from the species with the weakest leaders
        if diff >= 0:
            break
        take = min(-diff, counts[i])
        counts[i] -= take
        diff += take
    counts[first] += diff  # what is left over (or still missing) goes to the fittest leader's species
    return counts
