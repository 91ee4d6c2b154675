"""The Ray backend gives the serial backend's fitness (needs the optional `ray` extra)."""

from __future__ import annotations

import pytest
from conftest import RUNS, SIM, TASK

from neatm.evaluate import EvaluatorConfig, make_evaluator

pytestmark = pytest.mark.ray
ray = pytest.importorskip("ray")


def test_ray_actors_give_the_same_fitness_as_serial(genomes):
    def run(backend):
        config = EvaluatorConfig(backend=backend, workers=2, runs=RUNS, progress=False)
        with make_evaluator(config, TASK, SIM, 7) as evaluator:
            return evaluator.evaluate(genomes, 3), evaluator.evaluate(genomes[:2], 4)

    serial, ray_result = run("serial"), run("ray")
    for expected, got in zip(serial, ray_result, strict=True):
        assert (got.fitness == expected.fitness).all()
        assert got.episodes == expected.episodes
    assert not ray.is_initialized()  # the evaluator shut down the Ray it started
