"""The Ray backend gives the serial backend's fitness and survives dead actors (needs the `ray` extra)."""

from __future__ import annotations

from pathlib import Path

import pytest

from neatm.evaluate import EvaluatorConfig, make_evaluator

from .evaluate_scene import DECODER, RUNS, SIM, TASK

pytestmark = pytest.mark.ray
ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray for the module; its workers can import the test helpers."""
    here = str(Path(__file__).parent)
    ray.init(num_cpus=2, include_dashboard=False, runtime_env={"env_vars": {"PYTHONPATH": here}})
    yield
    ray.shutdown()


def test_ray_actors_give_the_same_fitness_as_serial(local_ray, genomes):
    def run(backend):
        # workers=0: one actor per CPU of the cluster (the local Ray has 2).
        config = EvaluatorConfig(backend=backend, workers=0, runs=RUNS, chunk_genomes=2, progress=False)
        with make_evaluator(config, TASK, SIM, 7, DECODER) as evaluator:
            result = evaluator.evaluate(genomes, 3)
            actors = len(evaluator.dispatcher.workers) if evaluator.dispatcher else 0
        return result, actors

    (serial, _), (on_ray, actors) = run("serial"), run("ray")
    assert actors == 2
    assert (on_ray.fitness == serial.fitness).all()
    assert on_ray.episodes == serial.episodes
    assert ray.is_initialized()  # an evaluator that joined a running Ray leaves it running


@pytest.mark.slow  # replacement actors start slowly (10-40 s on a loaded 2-core machine)
def test_dead_actor_is_replaced_and_its_unit_rerun(local_ray, tmp_path):
    from neatm.evaluate.dispatch import Dispatcher
    from neatm.evaluate.ray_backend import RayGroup

    from ._evaluate_helpers import die_once

    dispatcher = Dispatcher(RayGroup(die_once), 2, 2)
    units = [(str(tmp_path / "marker"), i) for i in range(4)]
    assert dict(dispatcher.map_unordered(units)) == {i: i * i for i in range(4)}
    assert dispatcher.replaced == 1
    dispatcher.close()
