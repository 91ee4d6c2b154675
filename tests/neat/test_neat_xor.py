"""NEAT with Stanley's settings solves XOR (a small subset of benchmarks/xor.py's 20 seeds)."""

import pytest

from neatm.neat import NEATConfig, minimal_genome
from neatm.neat.xor import XOR_TARGETS, run_xor, xor_outputs, xor_score


@pytest.mark.parametrize("seed", [1, 3, 5, 9])
def test_stanley_neat_solves_xor(seed):
    cfg = NEATConfig.stanley()
    run = run_xor(cfg, seed, generations=100)
    assert run.solved, f"seed {seed} did not solve XOR in 100 generations"
    out = xor_outputs(run.winner, cfg)
    assert ((out > 0.5) == (XOR_TARGETS > 0.5)).all()
    assert run.winner.hidden_nodes, "XOR needs a hidden node"
    assert run.evaluations <= 100 * cfg.population_size


def test_xor_score_by_hand():
    cfg = NEATConfig.stanley()
    blank = minimal_genome(2, 1)  # no links: the output is sigmoid(0) = 0.5 on every pattern
    assert xor_score(blank, cfg) == (pytest.approx((4 - 4 * 0.5) ** 2), False)


@pytest.mark.slow
def test_stanley_neat_solves_xor_in_19_of_20_seeds():
    cfg = NEATConfig.stanley()
    assert sum(run_xor(cfg, seed, generations=100).solved for seed in range(20)) >= 19
