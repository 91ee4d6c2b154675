"""Fixtures for the evaluator tests: random genomes of both methods."""

from __future__ import annotations

import pytest

from neatm.morph import make_population
from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome


@pytest.fixture(scope="session")
def genomes() -> list[Genome]:
    """Random initial genomes: three NEAT-M ones (minimal morphology), three on the Khepera morphology."""
    neatm = make_population("neatm", NEATConfig(), seed=0).ask()[:3]
    neat = make_population("neat", NEATConfig(), morphology="khepera", seed=0).ask()[:3]
    return neatm + neat
