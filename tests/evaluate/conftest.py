"""Fixtures for the evaluator tests: random genomes of both methods, a local Ray."""

from __future__ import annotations

from pathlib import Path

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


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray with 2 CPUs per test module, whose workers can import the test helpers (skipped
    without the `ray` extra)."""
    ray = pytest.importorskip("ray")
    here = str(Path(__file__).parent)
    ray.init(num_cpus=2, include_dashboard=False, runtime_env={"env_vars": {"PYTHONPATH": here}})
    yield ray
    ray.shutdown()
