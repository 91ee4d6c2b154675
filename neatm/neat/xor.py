"""XOR, NEAT's classic sanity task (Stanley and Miikkulainen 2002): fitness, the solved test, one run.

Fitness is Stanley's (4 - sum of absolute errors)^2; a genome solves XOR when all four outputs lie on
the right side of 0.5. Activation is the reference one (Encog semantics, ``config.activation_cycles``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .activation import activate
from .config import NEATConfig
from .genome import Genome
from .population import Population

XOR_INPUTS = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
XOR_TARGETS = np.array([0.0, 1.0, 1.0, 0.0])


def xor_outputs(genome: Genome, config: NEATConfig) -> np.ndarray:
    out, _ = activate(genome, XOR_INPUTS, cycles=config.activation_cycles, slope=config.sigmoid_slope)
    return out[:, 0]


def xor_score(genome: Genome, config: NEATConfig) -> tuple[float, bool]:
    """(fitness, solved) from one activation."""
    out = xor_outputs(genome, config)
    fitness = float((4.0 - np.abs(out - XOR_TARGETS).sum()) ** 2)
    return fitness, bool(np.all((out > 0.5) == (XOR_TARGETS > 0.5)))


@dataclass
class XorRun:
    solved: bool
    generations: int  # generations evaluated, the solving one included
    evaluations: int  # genomes evaluated up to and including the solving generation
    winner: Genome | None


def run_xor(config: NEATConfig, seed: int, generations: int = 100) -> XorRun:
    """Evolve until a genome solves XOR or ``generations`` generations have been evaluated."""
    population = Population(config, 2, 1, seed)
    evaluations = 0
    for gen in range(generations):
        genomes = population.ask()
        evaluations += len(genomes)
        scores = [xor_score(g, config) for g in genomes]
        population.tell([f for f, _ in scores])
        winner = next((g for g, (_, solved) in zip(genomes, scores, strict=True) if solved), None)
        if winner is not None:
            return XorRun(True, gen + 1, evaluations, winner)
    return XorRun(False, generations, evaluations, None)
