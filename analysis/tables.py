"""Tables 13/15 (summary of each group's best fitness per run) and 14/16 (t-test p-values between every
pair of groups within an experiment), as rows that are written to CSV and Markdown."""

from __future__ import annotations

import csv
import itertools
import math
from pathlib import Path

from analysis.runs import Group, Notes, RunRecord
from analysis.stats import summarise, t_tests

SUMMARY_COLUMNS = ("experiment", "method", "morphology", "runs", "max", "min", "mean", "std", "shapiro_p")
PVALUE_COLUMNS = ("experiment", "a", "b", "runs_a", "runs_b", "mean_a", "mean_b", "student_p", "welch_p")

Row = dict[str, object]


def summary_rows(groups: dict[Group, list[RunRecord]], notes: Notes) -> list[Row]:
    rows = []
    for g, runs in groups.items():
        s = summarise([r.final_best for r in runs])
        if s.caveat:
            notes.add(f"{g.experiment}/{g.label}: {s.caveat}")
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


def pvalue_rows(groups: dict[Group, list[RunRecord]], notes: Notes) -> list[Row]:
    rows = []
    experiments = sorted({g.experiment for g in groups})
    for exp in experiments:
        members = [g for g in groups if g.experiment == exp]
        if len(members) < 2:
            notes.add(f"{exp}: only one group ({members[0].label}), no t-test")
        for a, b in itertools.combinations(members, 2):
            xa, xb = [r.final_best for r in groups[a]], [r.final_best for r in groups[b]]
            t = t_tests(xa, xb)
            if t.caveat:
                notes.add(f"{exp}: {a.label} vs {b.label}: {t.caveat}")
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
