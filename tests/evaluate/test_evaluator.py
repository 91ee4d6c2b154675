"""The evaluator end to end: same fitness on every backend, CRN, faults, the scripted cooperation case."""

from __future__ import annotations

import dataclasses
import math
import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest
from omegaconf import OmegaConf

from neatm.evaluate import EvaluatorConfig, GenomeDecoder, make_evaluator, scenario_seeds
from neatm.evaluate.rollout import network_commands
from neatm.neat import NEATConfig, Population
from neatm.sim import KHEPERA, MINIMAL, TaskConfig, WorldBatch
from neatm.sim.native import NativeWorlds

from .evaluate_scene import DECODER, RUNS, SIM, TASK, forward_genome


def _evaluate(genomes, backend="serial", workers=0, generation=0, seed=7, decoder=DECODER, **config):
    config = EvaluatorConfig(backend=backend, workers=workers, runs=RUNS, progress=False, **config)
    with make_evaluator(config, TASK, SIM, seed, decoder) as evaluator:
        return evaluator.evaluate(genomes, generation)


@pytest.fixture(scope="module")
def serial(genomes):
    return _evaluate(genomes)


def test_config_is_a_structured_config_with_range_checks():
    config = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(EvaluatorConfig), {"backend": "ray"}))
    assert config.backend == "ray" and config.runs == 5  # table 12: 5 runs per genome
    for field, value in (("backend", "gpu"), ("workers", -1), ("runs", 0), ("chunk_worlds", 0),
                         ("chunk_genomes", 0), ("chunk_genomes", 1.5), ("start_method", "fork")):  # fmt: skip
        with pytest.raises(ValueError, match=field):
            EvaluatorConfig(**{field: value})


def test_scenario_seeds_depend_on_run_seed_and_generation_only():
    assert scenario_seeds(3, 5, 4) == scenario_seeds(3, 5, 4)
    assert len(set(scenario_seeds(3, 5, 4))) == 4
    assert scenario_seeds(3, 5, 2) == scenario_seeds(3, 5, 4)[:2]
    assert not set(scenario_seeds(3, 5, 4)) & set(scenario_seeds(3, 6, 4))
    assert not set(scenario_seeds(3, 5, 4)) & set(scenario_seeds(4, 5, 4))
    with pytest.raises(ValueError, match="generation"):
        scenario_seeds(3, -1, 4)


def test_result_shape_and_fitness_is_the_mean_over_runs(genomes, serial):
    assert serial.fitness.shape == (len(genomes),)
    assert [len(runs) for runs in serial.episodes] == [RUNS] * len(genomes)
    for fitness, runs in zip(serial.fitness, serial.episodes, strict=True):
        assert fitness == pytest.approx(np.mean([e.fitness for e in runs]))
    assert set(serial.timings) == {"physics", "sensing", "control", "activation", "other"}
    assert serial.timings["physics"] > 0 and serial.seconds > 0
    # The small world is meant to make things happen: otherwise the comparisons below prove little.
    assert len(set(serial.fitness)) > 1


@pytest.mark.parametrize(
    ("backend", "workers", "expected_workers"),
    [
        ("processes", 1, 1),
        ("processes", 2, 2),
        # workers=0: one actor per CPU of the cluster (the local Ray has 2).
        pytest.param("ray", 0, 2, marks=pytest.mark.ray, id="ray"),
    ],
)
def test_every_backend_gives_the_serial_fitness(request, genomes, serial, backend, workers, expected_workers):
    ray = request.getfixturevalue("local_ray") if backend == "ray" else None
    config = EvaluatorConfig(backend=backend, workers=workers, runs=RUNS, chunk_genomes=2, progress=False)
    with make_evaluator(config, TASK, SIM, 7, DECODER) as evaluator:
        result = evaluator.evaluate(genomes, 0)
        assert len(evaluator.dispatcher.workers) == expected_workers
    assert np.array_equal(result.fitness, serial.fitness)
    assert result.episodes == serial.episodes
    assert ray is None or ray.is_initialized()  # an evaluator that joined a running Ray leaves it running


def test_work_split_is_independent_of_workers_but_results_also_of_chunk_size(genomes, serial):
    # Units of one genome, of uneven sizes (4 + 2), or all at once instead of the default's: each world
    # and network is computed the same way, and each unit's episodes land on its own genomes.
    for config in ({"chunk_genomes": 1}, {"chunk_genomes": 4}, {"chunk_worlds": 100}):
        assert _evaluate(genomes, **config).episodes == serial.episodes, config


def test_units_hold_as_many_genomes_as_fill_chunk_worlds(genomes):
    def sizes(**config):
        config = EvaluatorConfig(backend="serial", runs=RUNS, progress=False, **config)
        with make_evaluator(config, TASK, SIM, 7, DECODER) as evaluator:
            return [len(unit.genomes) for unit in evaluator.units(genomes, 0)]

    assert len(genomes) == 6 and RUNS == 3
    assert sizes() == [1] * 6  # 5 worlds: one genome of 3 runs (at least one, even above the budget)
    assert sizes(chunk_worlds=2) == [1] * 6
    assert sizes(chunk_worlds=7) == [2, 2, 2]
    assert sizes(chunk_worlds=12) == [4, 2]
    assert sizes(chunk_worlds=7, chunk_genomes=5) == [5, 1]  # chunk_genomes overrides
    # every run from one layout in a world that draws nothing afterwards: one world scores a genome
    assert not SIM.draws_during_episode
    assert sizes(layouts="fixed") == [5, 1]


def test_common_random_numbers_identical_networks_get_identical_fitness(genomes):
    twin = genomes[4].copy(new_id=99)
    # Positions 1 and 6 fall in different units; all genomes meet the same scenarios.
    population = [genomes[3], genomes[4], genomes[0], genomes[1], genomes[2], genomes[5], twin]
    result = _evaluate(population)
    assert result.fitness[1] == result.fitness[6]
    assert result.episodes[1] == result.episodes[6]
    # A new generation draws new scenarios.
    other = _evaluate(population, generation=1)
    assert other.episodes[1] == other.episodes[6]
    assert other.episodes[1] != result.episodes[1]


def test_killed_worker_mid_generation_gives_the_same_fitness(genomes, serial):
    config = EvaluatorConfig(backend="processes", workers=2, runs=RUNS, chunk_genomes=1, progress=False)
    with make_evaluator(config, TASK, SIM, 7, DECODER) as evaluator:
        dispatcher = evaluator.dispatcher
        killed = []

        def kill_a_busy_worker():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not killed:
                busy = dispatcher.busy
                if busy:
                    os.kill(busy[0].pid, signal.SIGKILL)
                    killed.append(busy[0].pid)
                time.sleep(0.002)

        killer = threading.Thread(target=kill_a_busy_worker)
        killer.start()
        result = evaluator.evaluate(genomes, 0)
        killer.join()
        assert killed and killed[0] not in evaluator.worker_pids()
        assert dispatcher.replaced == 1
        assert result.episodes == serial.episodes
        # The replacement keeps serving the next generation.
        assert len(evaluator.worker_pids()) == 2


def test_scripted_team_cooperation_figures():
    # Only medium resources: one robot cannot move one (table 2), so every collection is cooperative.
    task = TaskConfig(name="medium", n_small=0, n_medium=3, n_large=0, n_robots=12, max_steps=150)
    config = EvaluatorConfig(backend="serial", runs=4, progress=False)
    with make_evaluator(config, task, SIM, 1, DECODER) as evaluator:
        (episodes,) = evaluator.evaluate([forward_genome()], 0).episodes
    # The same scenarios driven directly with the commands the network gives: full throttle.
    command = 2 * np.float32(1 / (1 + math.exp(-4.924273))) - 1
    worlds = WorldBatch([KHEPERA] * 4, scenario_seeds(1, 0, 4), task, SIM)
    while not worlds.done.all():
        worlds.observe()
        worlds.act(np.full((4, task.n_robots, 2), command))
        worlds.step()
    assert episodes == worlds.results()
    assert sum(e.value_collected for e in episodes) > 0
    for e in episodes:
        assert all(n >= 2 for n in e.collected_by)
        assert e.value_cooperative == e.value_collected == 2.0 * len(e.collected_by)


def test_non_finite_physics_ends_that_episode_with_a_recorded_failure(monkeypatch, genomes, serial):
    original = NativeWorlds.advance
    calls = {"n": 0}

    def advance(self, worlds, *args, **keywords):
        physics = original(self, worlds, *args, **keywords)
        calls["n"] += 1
        if calls["n"] == 5:  # a few control steps into the generation, as if one world's solver blew up
            self.records[worlds[0], 0] = math.nan
        return physics

    monkeypatch.setattr(NativeWorlds, "advance", advance)
    result = _evaluate(genomes)
    failed = [(g, r) for g, runs in enumerate(result.episodes) for r, e in enumerate(runs) if e.failure]
    assert len(failed) == 1
    g, r = failed[0]
    assert "non-finite" in result.episodes[g][r].failure
    assert np.isfinite(result.fitness).all()
    others = [(i, j) for i in range(len(genomes)) for j in range(RUNS) if (i, j) != (g, r)]
    assert all(result.episodes[i][j] == serial.episodes[i][j] for i, j in others)


def test_bad_input_is_refused_before_any_work(genomes):
    config = EvaluatorConfig(backend="serial", progress=False)
    evaluator = make_evaluator(config, TASK, SIM, 0, DECODER)
    with pytest.raises(ValueError, match="at least one genome"):
        evaluator.evaluate([], 0)
    with pytest.raises(ValueError, match="generation"):
        evaluator.evaluate(genomes, -1)
    three_outputs = genomes[0].copy()
    three_outputs.nodes.append(type(three_outputs.nodes[-1])(1000, three_outputs.output_nodes[0].type, 1000))
    with pytest.raises(ValueError, match="outputs"):
        evaluator.evaluate([three_outputs], 0)
    evaluator.close()
    with pytest.raises(RuntimeError, match="closed"):
        evaluator.evaluate(genomes, 0)
    with pytest.raises(ValueError, match="seed"):
        make_evaluator(config, TASK, SIM, -3, DECODER)


def test_networks_and_robots_come_from_the_decoder_given_to_make_evaluator():
    # A run builds its decoder from its NEAT config's activation_cycles and sigmoid_slope, the values its
    # operators use, and its evaluator config's stateful switch.
    config = EvaluatorConfig(backend="serial", runs=RUNS, progress=False, stateful=True)
    decoder = GenomeDecoder.for_run(NEATConfig(activation_cycles=2, sigmoid_slope=1.5), config)
    assert (decoder.cycles, decoder.slope, decoder.stateful, decoder.morphology) == (2, 1.5, True, None)
    with make_evaluator(config, TASK, SIM, 7, decoder) as evaluator:
        unit = evaluator.units([forward_genome()], 0)[0]
        assert pickle.loads(pickle.dumps(unit)).decoder == decoder  # travels to workers with each unit
    # A flat sigmoid turns the forward genome's full throttle into no motion, so nothing is collected.
    flat = dataclasses.replace(DECODER, slope=1e-9)
    with make_evaluator(config, TASK, SIM, 7, flat) as evaluator:
        still = evaluator.evaluate([forward_genome()], 0)
    moving = _evaluate([forward_genome()])
    assert all(e.value_collected == 0 for e in still.episodes[0])
    assert moving.fitness[0] > still.fitness[0]
    for bad in ({"cycles": 0}, {"slope": 0.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            dataclasses.replace(DECODER, **bad)


def test_a_decoder_with_a_fixed_morphology_gives_sensorless_genomes_that_robot():
    plain = Population(NEATConfig(), n_inputs=KHEPERA.n_inputs, n_outputs=2, seed=0).ask()[:2]
    fixed = dataclasses.replace(DECODER, morphology=KHEPERA)
    network, morphologies = fixed.decode(plain)
    assert morphologies == [KHEPERA, KHEPERA] and network.n_genomes == 2
    with pytest.raises(ValueError, match="carries no sensor gene"):
        DECODER.decode(plain)  # without the fixed morphology a genome must carry its sensors
    with pytest.raises(ValueError, match="inputs but morphology"):
        dataclasses.replace(DECODER, morphology=MINIMAL).decode(plain)
    # A genome carrying Khepera's sensors scores the same either way.
    genome = forward_genome()
    assert _evaluate([genome]).episodes == _evaluate([genome], decoder=fixed).episodes


def test_wheel_commands_are_the_network_outputs_mapped_onto_minus_one_to_one(genomes):
    network, _ = DECODER.decode(genomes[:2])
    observations = np.random.default_rng(0).uniform(0, 1, (2 * 3, 20, network.max_inputs)).astype(np.float32)
    outputs = network.activate(observations.reshape(2, -1, network.max_inputs))
    expected = (2.0 * outputs - 1.0).reshape(6, 20, 2).numpy().astype(np.float64)
    assert np.array_equal(network_commands(network, observations), expected)
