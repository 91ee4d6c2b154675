"""``python -m analysis.compare``: the report's tables 13-16 and figures 15-19 from the MLflow store.

Reads the training runs of one MLflow experiment (optionally one sweep), groups them by (experiment,
method, morphology) and writes to --out: ``summary.csv`` (table 13/15), ``pvalues.csv`` (table 14/16),
``tables.md`` (both, Markdown), ``fitness.png`` (figures 15-17/19), ``cooperation.png``, ``gallery.png``
(figure 18 style) and ``notes.md`` (every run left out and every statistic that could not be computed).
The same files are logged as an MLflow run of their own (tag ``kind=analysis``) with the p-values as
metrics, so the analysis shows in the UI beside the runs it summarises.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from mlflow.entities import Metric, Param, RunTag
from mlflow.tracking import MlflowClient

from analysis.figures import curve_figure, gallery_figure
from analysis.runs import (
    DEFAULT_EXPERIMENT,
    AnalysisError,
    Group,
    Notes,
    RunRecord,
    best_run,
    by_group,
    experiment_id,
    fetch_morphology,
    load_runs,
    tracking_uri,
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

FITNESS_METRICS = [("best_fitness", "best fitness")]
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


def analyse(
    client: MlflowClient,
    experiment: str,
    out: Path,
    sweep: str | None = None,
    include_running: bool = False,
    log: bool = True,
) -> Analysis:
    notes = Notes()
    records = load_runs(client, experiment, sweep, include_running, notes)
    out.mkdir(parents=True, exist_ok=True)
    if not records:
        (out / "notes.md").write_text(notes.markdown())
        scope = f"experiment {experiment!r}" + (f", sweep {sweep!r}" if sweep else "")
        raise AnalysisError(f"no usable training runs in {scope}; see {out / 'notes.md'}")
    groups = by_group(records)
    summary, pvalues = summary_rows(groups, notes), pvalue_rows(groups, notes)

    files = [out / name for name in ("summary.csv", "pvalues.csv")]
    write_csv(summary, SUMMARY_COLUMNS, files[0])
    write_csv(pvalues, PVALUE_COLUMNS, files[1])
    figures = {"fitness.png": FITNESS_METRICS, "cooperation.png": COOPERATION_METRICS}
    for name, metrics in figures.items():
        curve_figure(groups, metrics, out / name)
        files.append(out / name)
    gallery_figure(gallery_items(client, groups, notes), out / "gallery.png")
    files.append(out / "gallery.png")
    # Written last so that they carry every note, the gallery's included.
    (out / "tables.md").write_text(
        markdown(summary, SUMMARY_COLUMNS, "Best fitness per run (tables 13/15)")
        + "\n"
        + markdown(pvalues, PVALUE_COLUMNS, "Two-sided t-test p-values (tables 14/16)")
        + "\n"
        + notes.markdown().replace("# Notes", "## Notes", 1)
    )
    (out / "notes.md").write_text(notes.markdown())
    files += [out / "tables.md", out / "notes.md"]

    result = Analysis(summary, pvalues, notes, files)
    if log:
        result.run_id = log_analysis(client, experiment, sweep, include_running, result, len(records))
    return result


def log_analysis(
    client: MlflowClient, experiment: str, sweep: str | None, include_running: bool, result: Analysis, n: int
) -> str:
    tags = {"kind": "analysis", "mlflow.runName": "analysis" + (f"-{sweep}" if sweep else "")}
    if sweep:
        tags["sweep"] = sweep
    run = client.create_run(experiment_id(client, experiment), tags=tags)
    run_id = run.info.run_id
    metrics = [
        Metric(metric_key(kind, r["experiment"], r["a"], r["b"]), r[f"{kind}_p"], 0, 0)
        for r in result.pvalues
        for kind in ("student", "welch")
        if not math.isnan(r[f"{kind}_p"])
    ]
    params = [
        Param("sweep", sweep or ""),
        Param("include_running", str(include_running)),
        Param("runs", str(n)),
    ]
    client.log_batch(
        run_id, metrics=metrics, params=params, tags=[RunTag("notes", str(len(result.notes.lines)))]
    )
    for path in result.files:
        client.log_artifact(run_id, str(path))
    client.set_terminated(run_id)
    return run_id


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m analysis.compare", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--tracking-uri", help="MLflow store (default: $MLFLOW_TRACKING_URI or sqlite:///mlflow.db)"
    )
    p.add_argument("--experiment", default=DEFAULT_EXPERIMENT, help="MLflow experiment name (default: neatm)")
    p.add_argument("--sweep", help="only runs tagged with this sweep id")
    p.add_argument(
        "--out", type=Path, default=Path("analysis-out"), help="output folder (default: analysis-out)"
    )
    p.add_argument(
        "--include-running", action="store_true", help="count runs still going, with their best so far"
    )
    p.add_argument("--no-log", action="store_true", help="write the files only; log no MLflow run")
    args = p.parse_args(argv)
    if args.out.exists() and not args.out.is_dir():
        p.error(f"--out {args.out} exists and is not a folder")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # keep the report readable
    client = MlflowClient(tracking_uri=tracking_uri(args.tracking_uri))
    try:
        result = analyse(client, args.experiment, args.out, args.sweep, args.include_running, not args.no_log)
    except AnalysisError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(result.notes.markdown())
    print(f"wrote {', '.join(p.name for p in result.files)} to {args.out}")
    if result.run_id:
        print(f"logged as MLflow run {result.run_id} (kind=analysis)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
