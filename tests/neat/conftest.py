"""Fixtures of the NEAT core tests."""

from __future__ import annotations

import numpy as np
import pytest

from neatm.neat import InnovationTable, NEATConfig, ReproductionContext

from .neat_helpers import Ids


@pytest.fixture
def make_ctx():
    def make(config: NEATConfig | None = None, seed: int = 0, innovations: InnovationTable | None = None):
        return ReproductionContext(
            rng=np.random.default_rng(seed),
            innovations=innovations if innovations is not None else InnovationTable(100, 100),
            config=config or NEATConfig(),
            generation=1,
            new_genome_id=Ids(),
        )

    return make
