"""Tables 13/15 (summary of each group's best fitness per run) and 14/16 (t-test p-values between every
pair of groups within an experiment), as rows that are written to CSV and Markdown. Each is made of a
score per run: the training score (its best fitness, as the report's tables) or the held-out score (its
final best genome on layouts evolution never saw)."""

from __future__ import annotations

import csv
import itertools
import math
from pathlib import Path

from analysis.runs import TRAINING, Group, Notes, RunRecord
from analysis.stats import summarise, t_tests

SUMMARY_COLUMNS = ("experiment", "method", "morphology", "runs", "max", "min", "mean", "std", "shapiro_p")
PVALUE_COLUMNS = ("experiment", "a", "b", "runs_a", "runs_b", "mean_a", "mean_b", "student_p", "welch_p")

Row = dict[str, object]


def _on(score: str) -> str:
    return "" if score == TRAINING else " on held-out layouts"


def scored(groups: dict[Group, list[RunRecord]], score: str, notes: Notes) -> dict[Group, list[float]]:
    """Each group's sample of ``score`` (``training`` or ``heldout``); runs without one are noted."""
    out = {}
    for g, runs in groups.items():
        values = [r.score(score) for r in runs if not math.isnan(r.score(score))]
        if len(values) < len(runs):
            notes.add(f"{g.experiment}/{g.label}: {len(runs) - len(values)} run(s) logged no held-out score")
        if values:
            out[g] = values
    return out


def summary_rows(groups: dict[Group, list[RunRecord]], notes: Notes, score: str = TRAINING) -> list[Row]:
    rows = []
    for g, values in scored(groups, score, notes).items():
        s = summarise(values)
        if s.caveat:
            notes.add(f"{g.experiment}/{g.label}{_on(score)}: {s.caveat}")
        rows.append(
            {
                "experiment": g.experiment,
                "method": g.method,
                "morphology": g.morphology,
                "runs": s.n,
                "max": s.maximum,
                "min": s.minimum,
                "mean": s.mean,
                "std": s.std,
                "shapiro_p": s.shapiro_p,
            }
        )
    return rows


def pvalue_rows(groups: dict[Group, list[RunRecord]], notes: Notes, score: str = TRAINING) -> list[Row]:
    rows = []
    samples = scored(groups, score, notes)
    experiments = sorted({g.experiment for g in samples})
    for exp in experiments:
        members = [g for g in samples if g.experiment == exp]
        if len(members) < 2:
            notes.add(f"{exp}: only one group ({members[0].label}){_on(score)}, no t-test")
        for a, b in itertools.combinations(members, 2):
            xa, xb = samples[a], samples[b]
            t = t_tests(xa, xb)
            if t.caveat:
                notes.add(f"{exp}: {a.label} vs {b.label}{_on(score)}: {t.caveat}")
            rows.append(
                {
                    "experiment": exp,
                    "a": a.label,
                    "b": b.label,
                    "runs_a": len(xa),
                    "runs_b": len(xb),
                    "mean_a": sum(xa) / len(xa),
                    "mean_b": sum(xb) / len(xb),
                    "student_p": t.student_p,
                    "welch_p": t.welch_p,
                }
            )
    return rows


def write_csv(rows: list[Row], columns: tuple[str, ...], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)


def _cell(value: object, column: str) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        # Small p-values stay readable (the report prints 0.005); scores get two decimals as in table 13.
        return f"{value:.3g}" if column.endswith("_p") else f"{value:.2f}"
    return str(value)


def markdown(rows: list[Row], columns: tuple[str, ...], title: str) -> str:
    lines = [f"## {title}", "", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(r[c], c) for c in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"
