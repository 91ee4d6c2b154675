"""One generation's numbers under the metric names of docs/INTERFACES.md "Tracking (MLflow)".

A pure function of what the loop already holds (the evaluation result and the genomes it scored), so the
same figures go to MLflow, into the checkpoint's history and onto the progress line.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from neatm.evaluate.base import GenerationResult
from neatm.neat.genome import Genome
from neatm.neat.speciation import Species
from neatm.sim import EpisodeResult

#: The per-generation metric names, in the order a progress line shows the first few.
GENERATION_METRICS = (
    "best_fitness",
    "best_new_child",
    "mean_fitness",
    "median_fitness",
    "best_so_far",
    "best_value_collected",
    "mean_value_collected",
    "best_steps",
    "mean_steps",
    "coop_share",
    "best_coop_share",
    "species_count",
    "compat_threshold",
    "mean_distance",
    "mean_sensors",
    "mean_hidden_nodes",
    "mean_links",
    "eval_seconds",
    "failed_episodes",
)


def _coop_share(episodes: Sequence[EpisodeResult]) -> float:
    """Share of the collected value moved by 2+ robots; 0 when nothing was collected."""
    collected = sum(e.value_collected for e in episodes)
    return float(sum(e.value_cooperative for e in episodes) / collected) if collected > 0 else 0.0


def episode_summary(episodes: Sequence[EpisodeResult]) -> dict[str, float]:
    """One genome's episodes in three numbers: kept for genomes whose score is carried to later
    generations unevaluated (Encog's elites), so their ``best_*`` figures stay available."""
    return {
        "value_collected": float(np.mean([e.value_collected for e in episodes])),
        "steps": float(np.mean([e.steps for e in episodes])),
        "coop_share": _coop_share(episodes),
    }


def mean_leader_distance(species: Sequence[Species], distance: Callable[[Genome, Genome], float]) -> float:
    """Mean compatibility distance of every genome to its species' leader (a leader's own is 0).

    Members whose distance to a leader that replaced the one they joined is not finite (no matching
    gene) are left out of the mean; NaN when there is no finite one.
    """
    d = np.array([distance(g, s.leader) for s in species for g in s.members], dtype=float)
    finite = d[np.isfinite(d)]
    return float(finite.mean()) if finite.size else math.nan


def generation_metrics(
    genomes: Sequence[Genome],
    result: GenerationResult,
    best_summary: dict[str, float],
    *,
    best_so_far: float,
    species_count: int,
    compat_threshold: float,
    mean_distance: float,
) -> dict[str, float]:
    """The contract's per-generation metrics.

    ``genomes`` is the whole scored population (after ``tell``): fitness statistics and structure are
    over it. ``result`` holds the episodes of the genomes evaluated this generation (elites keep their
    scores unevaluated), so ``mean_value_collected``, ``mean_steps``, ``coop_share`` and
    ``failed_episodes`` are over those episodes; ``best_summary`` is the population best's
    ``episode_summary``. ``mean_sensors`` counts input nodes, the bottom sensor included, as the report
    counts sensors (its Khepera morphology has "a total of 7"). ``best_new_child`` is the best score
    among the genomes evaluated this generation (the first one's whole population; later the new
    children, elites and the carried best left out): the report's stats file (facts sheet (g)), whose
    curve can fall, unlike ``best_fitness``. ``mean_distance`` is ``mean_leader_distance`` of the species.
    """
    fitness = np.array([g.fitness for g in genomes], dtype=float)
    if not np.all(np.isfinite(fitness)):
        raise ValueError("generation_metrics needs a scored population (call it after tell)")
    every = [e for runs in result.episodes for e in runs]
    best = float(fitness.max())
    return {
        "best_fitness": best,
        "best_new_child": float(np.max(result.fitness)),
        "mean_fitness": float(fitness.mean()),
        "median_fitness": float(np.median(fitness)),
        "best_so_far": float(max(best_so_far, best)),
        "best_value_collected": best_summary["value_collected"],
        "mean_value_collected": float(np.mean([e.value_collected for e in every])),
        "best_steps": best_summary["steps"],
        "mean_steps": float(np.mean([e.steps for e in every])),
        "coop_share": _coop_share(every),
        "best_coop_share": best_summary["coop_share"],
        "species_count": float(species_count),
        "compat_threshold": float(compat_threshold),
        "mean_distance": float(mean_distance),
        "mean_sensors": float(np.mean([g.n_inputs for g in genomes])),
        "mean_hidden_nodes": float(np.mean([len(g.hidden_nodes) for g in genomes])),
        "mean_links": float(np.mean([len(g.enabled_links) for g in genomes])),
        "eval_seconds": float(result.seconds),
        "failed_episodes": float(sum(e.failure is not None for e in every)),
    }
