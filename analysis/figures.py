"""Figures 15-17/19 (best fitness against generation), the cooperation curves, and the figure-18 style
gallery of each group's best morphology (drawn by ``neatm.morph.draw``), written as PNG files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

# Figure objects without pyplot: no global backend state, PNGs rendered by Agg, nothing needs a display.
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from analysis.runs import FINISHED, Group, RunRecord
from neatm.morph.draw import draw_morphology
from neatm.sim.morphology import Morphology


def stacked(runs: list[RunRecord], metric: str) -> np.ndarray:
    """(runs, generations) of one metric. A finished run that stopped early (converged) holds its last
    value, so the mean over seeds does not turn into the mean of the slow runs only; a run still going
    is NaN past its last generation."""
    curves = [(r, r.curves[metric]) for r in runs if np.isfinite(r.curves[metric]).any()]
    if not curves:
        return np.empty((0, 0))
    out = np.full((len(curves), max(c.size for _, c in curves)), np.nan)
    for i, (r, c) in enumerate(curves):
        out[i, : c.size] = c
        if r.status == FINISHED:
            out[i, c.size :] = c[np.isfinite(c)][-1]
    return out


def mean_band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs and a one-standard-deviation band, per generation, over the runs that have it."""
    counts = np.isfinite(values).sum(axis=0)
    safe = np.where(np.isfinite(values), values, 0.0)
    mean = safe.sum(axis=0) / np.maximum(counts, 1)
    var = ((safe - mean) ** 2 * np.isfinite(values)).sum(axis=0) / np.maximum(counts - 1, 1)
    mean[counts == 0] = np.nan
    std = np.where(counts > 1, np.sqrt(var), 0.0)
    return mean, mean - std, mean + std


def curve_figure(groups: dict[Group, list[RunRecord]], metrics: list[tuple[str, str]], path: Path) -> None:
    """One panel per (metric, experiment); one line per group: mean over seeds with a +-1 std band."""
    experiments = sorted({g.experiment for g in groups})
    fig = Figure(figsize=(5 * len(experiments), 3.6 * len(metrics)), layout="constrained")
    axes = fig.subplots(len(metrics), len(experiments), squeeze=False)
    for row, (metric, ylabel) in enumerate(metrics):
        for col, exp in enumerate(experiments):
            ax = axes[row][col]
            for g, runs in groups.items():
                values = stacked(runs, metric) if g.experiment == exp else np.empty((0, 0))
                if values.size == 0:
                    continue
                mean, low, high = mean_band(values)
                gens = np.arange(mean.size)
                (line,) = ax.plot(gens, mean, label=f"{g.label}, {values.shape[0]} runs")
                ax.fill_between(gens, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
            ax.set_title(exp)
            ax.set_xlabel("generation")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.set_ylabel(ylabel)
            if ax.lines:
                ax.legend(fontsize=8)
            else:
                ax.text(0.5, 0.5, f"no {metric} logged", ha="center", va="center", transform=ax.transAxes)
    fig.savefig(path, dpi=120, bbox_inches="tight")


def gallery_figure(items: list[tuple[str, Morphology | None]], path: Path) -> None:
    """Each group's best morphology; a group whose best run has no morphology artifact gets an empty panel."""
    cols = max(1, min(4, len(items)))
    rows = max(1, -(-len(items) // cols))
    fig = Figure(figsize=(3.4 * cols, 3.8 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, (title, morphology) in zip(axes.flat, items, strict=False):
        if morphology is None:
            ax.text(0.5, 0.5, f"{title}\n(no morphology artifact)", ha="center", va="center", fontsize=8)
        else:
            draw_morphology(ax, morphology)  # figure 18's drawing, from the NEAT-M package
            ax.set_title(f"{title}\n{ax.get_title()}", fontsize=8)
    fig.savefig(path, dpi=120, bbox_inches="tight")
