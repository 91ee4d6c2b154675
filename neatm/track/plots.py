"""The pictures a run stores: the fitness curve (best, best new child, mean and best so far against
generation)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # runs write files, often with no display (cluster jobs, tests)
import matplotlib.pyplot as plt  # noqa: E402


def fitness_curve(
    history: Sequence[Mapping[str, float]],
    path: str | Path,
    title: str = "",
    stop_fitness: float | None = None,
) -> Path:
    """Plot ``history`` (one metrics dict per generation, 0-based) to a PNG at ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    gens = list(range(len(history)))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    try:
        # Best so far is wide and pale underneath: it coincides with the best wherever the best holds.
        ax.plot(gens, [h["best_so_far"] for h in history], "-", lw=5, alpha=0.3, label="best so far")
        for key, style in (("best_fitness", "-"), ("best_new_child", "-."), ("mean_fitness", "--")):
            if all(key in h for h in history):  # best_new_child: not in histories older than it
                ax.plot(gens, [h[key] for h in history], style, label=key.replace("_", " "))
        # The best genome's held-out score, where the run scored it (every evaluator.heldout_every
        # generations and after the last).
        heldout = [g for g in gens if "heldout_fitness" in history[g]]
        if heldout:
            scores = [history[g]["heldout_fitness"] for g in heldout]
            ax.plot(heldout, scores, "o", label="best's held-out fitness")
        if stop_fitness is not None:
            ax.axhline(stop_fitness, color="grey", linewidth=0.8, label=f"convergence ({stop_fitness:g})")
        ax.set_xlabel("generation")
        ax.set_ylabel("fitness")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(path)
    finally:
        plt.close(fig)
    return path
