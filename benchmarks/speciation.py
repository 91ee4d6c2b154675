"""Speciation of NEAT + Khepera and NEAT-M (minimal start) under protocol=report and protocol=original.

The configs are composed from conf/ exactly as a training run composes them (`+experiment=exp1
method=... protocol=...`, population 100), so the figures follow the presets. Fitness is a cheap
stand-in, not the foraging world: on 32 fixed random input vectors, how closely a genome's two outputs
follow a fixed function of its first three input columns (output 0 = column 1, output 1 = 1 - column 2),
as 100 x (1 - mean absolute error). It gives selection something to act on in seconds; the speciation
figures at generation 0 do not depend on it at all (the initial genomes are drawn before any score).

For each case, at generation 0 (after the first tell) and after ``--generations`` more: the species
count, the compatibility threshold, and the median pairwise compatibility distance of the population
(the population's own distance: equation 3, or equation 4 for NEAT-M) over the compatible pairs, and
the share of pairs with no matching gene (incompatible). A third row per case, ``N=1``, is the report
preset with Encog's raw counts, which was neatm's behaviour before the presets. The last line gives the
generation-0 species counts of the two presets.

    python benchmarks/speciation.py [--generations 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir

from neatm.morph import make_population
from neatm.neat import Population, activate
from neatm.train.config import to_train_config
from neatm.train.loop import EVOLUTION_STREAM

CONF = Path(__file__).resolve().parents[1] / "conf"
CASES = (("khepera", "neat"), ("neatm", "neatm"))
PROTOCOLS = ("report", "original")
#: protocol name -> the preset and overrides it is composed with
VARIANTS = {"report": ("report",), "original": ("original",), "N=1": ("report", "neat.distance_n=one")}


def stand_in_fitness(population: Population, genomes, inputs: np.ndarray) -> list[float]:
    cfg = population.config
    target = np.stack([inputs[:, 1], 1.0 - inputs[:, 2]], axis=1)
    scores = []
    for g in genomes:
        out, _ = activate(g, inputs[:, : g.n_inputs], cycles=cfg.activation_cycles, slope=cfg.sigmoid_slope)
        scores.append(100.0 * (1.0 - float(np.mean(np.abs(out - target)))))
    return scores


def distances(population: Population) -> tuple[float, float]:
    """(median of the finite pairwise distances, share of incompatible pairs)."""
    d = np.array([population.distance(a, b) for a, b in itertools.combinations(population.genomes, 2)])
    finite = d[np.isfinite(d)]
    return float(np.median(finite)) if finite.size else math.inf, 1.0 - finite.size / d.size


def describe(population: Population) -> tuple[int, float, float, float]:
    return (len(population.species), population.threshold, *distances(population))


def run_case(method: str, variant: str, generations: int, seed: int) -> list[tuple[int, float, float, float]]:
    protocol, *extra = VARIANTS[variant]
    overrides = ["+experiment=exp1", f"method={method}", f"protocol={protocol}", *extra]
    with initialize_config_dir(version_base="1.3", config_dir=str(CONF)):
        cfg = compose("config", overrides=overrides)
    config = to_train_config(cfg)
    stream = np.random.SeedSequence(seed, spawn_key=(EVOLUTION_STREAM,))
    population = make_population(method, config.neat, config.morph, config.morphology.name, stream)
    inputs = np.random.default_rng(seed + 1).random((32, config.morph.max_sensors))
    rows = []
    for generation in range(generations + 1):
        genomes = population.ask()
        population.tell(stand_in_fitness(population, genomes, inputs))
        if generation in (0, generations):
            rows.append(describe(population))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generations", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.generations < 1:
        ap.error("--generations must be >= 1")
    print(f"population 100, stand-in fitness (no world), seed {args.seed}")
    print(
        f"{'case':<8} {'protocol':<9} {'generation':>10} {'species':>8} {'threshold':>10} "
        f"{'median d':>9} {'incompatible':>12}"
    )
    gen0 = {}
    for (name, method), variant in itertools.product(CASES, VARIANTS):
        rows = run_case(method, variant, args.generations, args.seed)
        gen0[name, variant] = rows[0][0]
        for generation, (species, threshold, median, apart) in zip((0, args.generations), rows, strict=True):
            print(
                f"{name:<8} {variant:<9} {generation:>10} {species:>8} {threshold:>10.2f} {median:>9.2f} "
                f"{apart:>12.0%}"
            )
    print(
        "speciation: "
        + " ".join(
            f"{name}_species_{protocol}={gen0[name, protocol]}" for protocol in PROTOCOLS for name, _ in CASES
        )
    )


if __name__ == "__main__":
    main()
