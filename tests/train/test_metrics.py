"""Per-generation metrics under the contract's names, from a hand-built evaluation result."""

from __future__ import annotations

import math

import numpy as np
import pytest

from neatm.evaluate.base import GenerationResult
from neatm.neat.genome import Genome, LinkGene, NodeGene, NodeType
from neatm.neat.speciation import Species
from neatm.sim import EpisodeResult
from neatm.track import GENERATION_METRICS, episode_summary, generation_metrics, mean_leader_distance


def _genome(gid: int, fitness: float, n_inputs: int, hidden: int, links: int) -> Genome:
    nodes = [NodeGene(0, NodeType.BIAS, 0)]
    nodes += [NodeGene(1 + i, NodeType.INPUT, 1 + i) for i in range(n_inputs)]
    nodes += [NodeGene(100 + i, NodeType.OUTPUT, 100 + i) for i in range(2)]
    nodes += [NodeGene(200 + i, NodeType.HIDDEN, 200 + i) for i in range(hidden)]
    g = Genome(gid, nodes, [LinkGene(i, 0, 100, 0.5, enabled=i % 2 == 0) for i in range(links)])
    g.fitness = fitness
    return g


def _episode(value: float, coop: float, steps: int, failure: str | None = None) -> EpisodeResult:
    return EpisodeResult(
        fitness=0.0,
        value_collected=value,
        value_total=30.0,
        steps=steps,
        value_cooperative=coop,
        failure=failure,
    )


def test_generation_metrics():
    # Genome 0 is an elite carried unevaluated; genomes 1 and 2 were evaluated (2 runs each).
    genomes = [_genome(0, 50.0, 3, 0, 4), _genome(1, 10.0, 7, 2, 6), _genome(2, 30.0, 5, 1, 2)]
    result = GenerationResult(
        fitness=np.array([10.0, 30.0]),
        episodes=[
            [_episode(3.0, 0.0, 1000), _episode(1.0, 1.0, 800)],
            [_episode(6.0, 6.0, 600, failure="non-finite"), _episode(0.0, 0.0, 1000)],
        ],
        seconds=4.5,
    )
    elite = {"value_collected": 9.0, "steps": 700.0, "coop_share": 0.25}
    m = generation_metrics(
        genomes, result, elite, best_so_far=60.0, species_count=3, compat_threshold=2.9, mean_distance=1.5
    )
    assert set(m) == set(GENERATION_METRICS)
    assert m["best_fitness"] == 50.0 and m["mean_fitness"] == 30.0 and m["median_fitness"] == 30.0
    # the report's curve: the best of the genomes evaluated this generation, the elite's 50 left out
    assert m["best_new_child"] == 30.0 and m["mean_distance"] == 1.5
    assert m["best_so_far"] == 60.0
    assert (m["best_value_collected"], m["best_steps"], m["best_coop_share"]) == (9.0, 700.0, 0.25)
    assert m["mean_value_collected"] == pytest.approx(2.5)
    assert m["mean_steps"] == pytest.approx(850.0)
    assert m["coop_share"] == pytest.approx(7.0 / 10.0)
    assert m["failed_episodes"] == 1.0
    assert m["mean_sensors"] == 5.0 and m["mean_hidden_nodes"] == 1.0
    assert m["mean_links"] == pytest.approx((2 + 3 + 1) / 3)
    assert (m["species_count"], m["compat_threshold"], m["eval_seconds"]) == (3.0, 2.9, 4.5)


def test_episode_summary_with_nothing_collected():
    s = episode_summary([_episode(0.0, 0.0, 10_000)])
    assert s == {"value_collected": 0.0, "steps": 10_000.0, "coop_share": 0.0}


def test_unscored_population_is_refused():
    result = GenerationResult(np.array([1.0]), [[_episode(1.0, 0.0, 5)]])
    with pytest.raises(ValueError, match="after tell"):
        generation_metrics(
            [_genome(0, float("nan"), 1, 0, 1)],
            result,
            {},
            best_so_far=0.0,
            species_count=1,
            compat_threshold=3.0,
            mean_distance=0.0,
        )


def test_mean_leader_distance():
    leader, near, far, alien = (_genome(i, 1.0, 1, 0, 1) for i in range(4))
    gaps = {(1, 0): 1.0, (2, 0): 3.0, (3, 0): float("inf"), (0, 0): 0.0}
    species = [Species(0, leader, [leader, near, far, alien])]
    # the leader's own 0 counts, the incompatible member does not
    assert mean_leader_distance(species, lambda a, b: gaps[a.id, b.id]) == pytest.approx(4.0 / 3)
    assert math.isnan(mean_leader_distance([Species(0, leader, [alien])], lambda a, b: gaps[a.id, b.id]))
