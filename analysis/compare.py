"""``python -m analysis.compare``: the report's tables 13-16 and figures 15-19 from the MLflow store.

Reads the training runs of one MLflow experiment (optionally some sweeps or methods), groups them by
(experiment, method, morphology) and writes to --out: ``summary.csv`` (table 13/15), ``pvalues.csv``
(table 14/16: every pair of groups within an experiment), both on each run's training score as the
report has them, and ``summary_heldout.csv``, ``pvalues_heldout.csv`` on its held-out score (the final
best genome on layouts evolution never saw, ``heldout_fitness``; when the runs logged one, so that a
lucky mean or an overfitted layout shows), ``tables.md`` (all of them, Markdown, with the notes),
``fitness.png`` (figures 15-17/19), ``cooperation.png``, ``gallery.png`` (figure 18 style) and
``notes.md`` (every run left out and every statistic that could not be computed). The same files are
logged as an MLflow run of their own (tag ``kind=analysis``) with the p-values as metrics, so the
analysis shows in the UI beside the runs it summarises.

Tables 13/14: ``--sweep report-grid``. Tables 15/16 (Khepera against the evolved morphologies):
``--sweep report-grid --sweep fixed-morphology --method neat``.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from mlflow.entities import Metric, Param
from mlflow.tracking import MlflowClient

from analysis.figures import curve_figure, gallery_figure
from analysis.runs import (
    HELDOUT,
    AnalysisError,
    Group,
    Notes,
    Query,
    RunRecord,
    best_run,
    by_group,
    command_parser,
    fetch_morphology,
    find_experiment,
    load_runs,
    run_command,
)
from analysis.tables import (
    PVALUE_COLUMNS,
    SUMMARY_COLUMNS,
    Row,
    markdown,
    pvalue_rows,
    summary_rows,
    write_csv,
)
from neatm.sim.morphology import Morphology

FITNESS_METRICS = [
    ("best_fitness", "best fitness"),
    # the best of each generation's evaluated genomes: the report's stats-file curve, which can fall
    ("best_new_child", "best new child"),
]
COOPERATION_METRICS = [
    ("coop_share", "cooperative share (all genomes)"),
    ("best_coop_share", "cooperative share (best genome)"),
]


@dataclass
class Analysis:
    summary: list[Row]
    pvalues: list[Row]
    notes: Notes
    files: list[Path]
    run_id: str | None = None
    #: Tables 13/14 again on the held-out scores; empty when no run logged one.
    heldout_summary: list[Row] = field(default_factory=list)
    heldout_pvalues: list[Row] = field(default_factory=list)


def metric_key(kind: str, experiment: str, a: str, b: str) -> str:
    """``p_student/exp2/neat_khepera_vs_neatm_minimal``: MLflow metric names allow only letters, digits
    and _ - . /, which labels such as "neat (exp2-best)" do not fit."""

    def clean(part: str) -> str:
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", part).strip("_.") or "_"

    return f"p_{kind}/{clean(experiment)}/{clean(a)}_vs_{clean(b)}"


def gallery_items(
    client: MlflowClient, groups: dict[Group, list[RunRecord]], notes: Notes
) -> list[tuple[str, Morphology | None]]:
    items = []
    for g, runs in groups.items():
        best = best_run(runs)
        title = f"{g.experiment} {g.label}\nbest {best.final_best:.2f} (seed {best.seed or '?'})"
        items.append((title, fetch_morphology(client, best, notes)))
    return items


def analyse(client: MlflowClient, query: Query, out: Path, log: bool = True) -> Analysis:
    notes = Notes()
    records = load_runs(client, query, notes)
    out.mkdir(parents=True, exist_ok=True)
    if not records:
        (out / "notes.md").write_text(notes.markdown())
        raise AnalysisError(f"no usable training runs in {query}; see {out / 'notes.md'}")
    groups = by_group(records)
    summary, pvalues = summary_rows(groups, notes), pvalue_rows(groups, notes)
    heldout_summary: list[Row] = []
    heldout_pvalues: list[Row] = []
    if any(not math.isnan(r.final_heldout) for r in records):
        heldout_summary = summary_rows(groups, notes, HELDOUT)
        heldout_pvalues = pvalue_rows(groups, notes, HELDOUT)
    else:
        notes.add("no run logged a held-out score (heldout_fitness): tables 13/14 on the training score only")

    held = "Held-out fitness per run, the final best genome on layouts evolution never saw"
    tables = [
        ("summary.csv", summary, SUMMARY_COLUMNS, "Best fitness per run (tables 13/15)"),
        ("pvalues.csv", pvalues, PVALUE_COLUMNS, "Two-sided t-test p-values (tables 14/16)"),
    ]
    if heldout_summary:
        tables += [
            ("summary_heldout.csv", heldout_summary, SUMMARY_COLUMNS, f"{held} (tables 13/15)"),
            ("pvalues_heldout.csv", heldout_pvalues, PVALUE_COLUMNS, f"{held}: t-tests (tables 14/16)"),
        ]
    files = []
    for name, rows, columns, _ in tables:
        write_csv(rows, columns, out / name)
        files.append(out / name)
    figures = {"fitness.png": FITNESS_METRICS, "cooperation.png": COOPERATION_METRICS}
    for name, metrics in figures.items():
        curve_figure(groups, metrics, out / name)
        files.append(out / name)
    gallery_figure(gallery_items(client, groups, notes), out / "gallery.png")
    files.append(out / "gallery.png")
    # Written last so that they carry every note, the gallery's included.
    (out / "tables.md").write_text(
        f"# Analysis of {query}\n\n"
        + "".join(markdown(rows, columns, title) + "\n" for _, rows, columns, title in tables)
        + notes.markdown().replace("# Notes", "## Notes", 1)
    )
    (out / "notes.md").write_text(notes.markdown())
    files += [out / "tables.md", out / "notes.md"]

    result = Analysis(
        summary, pvalues, notes, files, heldout_summary=heldout_summary, heldout_pvalues=heldout_pvalues
    )
    if log:
        result.run_id = log_analysis(client, query, result, len(records))
    return result


def log_analysis(client: MlflowClient, query: Query, result: Analysis, n_runs: int) -> str:
    """The analysis as an MLflow run beside the training runs: files as artifacts, p-values as metrics."""
    name = "analysis" + "".join(f"-{s}" for s in query.sweeps)
    tags = {"kind": "analysis", "mlflow.runName": name}
    if len(query.sweeps) == 1:
        tags["sweep"] = query.sweeps[0]
    run_id = client.create_run(find_experiment(client, query.experiment), tags=tags).info.run_id
    # A dict: two morphology files with the same stem give the same key, and MLflow refuses repeats.
    pvalues = {
        metric_key(prefix + kind, r["experiment"], r["a"], r["b"]): r[f"{kind}_p"]
        for prefix, rows in (("", result.pvalues), ("heldout_", result.heldout_pvalues))
        for r in rows
        for kind in ("student", "welch")
        if not math.isnan(r[f"{kind}_p"])
    }
    metrics = [Metric(key, value, 0, 0) for key, value in pvalues.items()]
    params = [
        Param("sweeps", ",".join(query.sweeps)),
        Param("methods", ",".join(query.methods)),
        Param("include_running", str(query.include_running)),
        Param("runs", str(n_runs)),
        Param("notes", str(len(result.notes.lines))),
    ]
    client.log_batch(run_id, metrics=metrics, params=params)
    for path in result.files:
        client.log_artifact(run_id, str(path))
    client.set_terminated(run_id)
    return run_id


def parse_args(argv: list[str] | None) -> tuple[argparse.Namespace, Query]:
    p = command_parser("analysis.compare", __doc__)
    p.add_argument("--method", action="append", default=[], help="only this method (repeatable)")
    p.add_argument(
        "--out", type=Path, default=Path("outputs/analysis"), help="output folder (default: outputs/analysis)"
    )
    p.add_argument(
        "--include-running", action="store_true", help="count runs still going, with their best so far"
    )
    p.add_argument("--no-log", action="store_true", help="write the files only; log no MLflow run")
    args = p.parse_args(argv)
    if args.out.exists() and not args.out.is_dir():
        p.error(f"--out {args.out} exists and is not a folder")
    try:
        query = Query(args.experiment, tuple(args.sweep), tuple(args.method), args.include_running)
    except AnalysisError as e:
        p.error(str(e))
    return args, query


def report(client: MlflowClient, args: argparse.Namespace, query: Query) -> str:
    result = analyse(client, query, args.out, log=not args.no_log)
    lines = [result.notes.markdown(), f"wrote {', '.join(p.name for p in result.files)} to {args.out}"]
    if result.run_id:
        lines.append(f"logged as MLflow run {result.run_id} (kind=analysis)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    return run_command(argv, parse_args, report)


if __name__ == "__main__":
    sys.exit(main())
