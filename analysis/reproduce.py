"""``python -m analysis.reproduce``: docs/reproduction.md, table 13's experiment-1 row, from the store.

Reads one study's training runs (default ``--sweep reproduce-exp1``, sweeps/reproduce_exp1.yaml) and writes a
Markdown page with, per case (set-up x method): every run (seed, generations, whether and when it
converged, best training score, held-out score, code version, the command that ran it); the report's
table-13 figures beside neatm's max / min / mean / sd of the training and the held-out score and the
generations to convergence; each case's training scores against the report's ten runs (Welch's t-test
from table 13's summary, Fisher's exact test on how many converged); the t-tests between the methods of
each set-up on both scores; the fitness curves (figures 15-17: each run's ``best_new_child``, the
report's curve, and its best so far); and, when ``python -m analysis.sensitivity`` has measured them,
the champions' sensitivity to each set-up switch.
"""

from __future__ import annotations

import argparse
import datetime
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mlflow.tracking import MlflowClient

from analysis import sensitivity
from analysis.runs import (
    FINISHED,
    HELDOUT,
    TRAINING,
    AnalysisError,
    Notes,
    Query,
    RunRecord,
    command_parser,
    load_runs,
    run_command,
    tracking_uri,
)
from analysis.stats import MIN_TTEST, fisher_counts, summarise, t_tests, t_tests_against_summary

DEFAULT_SWEEP = "reproduce-exp1"
#: Table 13, experiment 1 (10 runs per method; "Normality test p-value" is Shapiro-Wilk), table 14's p,
#: and section 5: "Both methods had runs in which they converged after only 3 generations."
REPORT = {
    "neatm": {"runs": 10, "max": 112.63, "min": 110.01, "mean": 110.93, "std": 0.94, "shapiro_p": 0.06},
    "neat": {"runs": 10, "max": 113.59, "min": 110.31, "mean": 111.57, "std": 1.03, "shapiro_p": 0.59},
}
REPORT_P = 0.17
REPORT_CONVERGENCE = "some after 3"
STOP_FITNESS = 110.0


@dataclass(frozen=True)
class Case:
    """One column of the reproduction: a method under one set-up."""

    setup: str
    method: str

    @property
    def label(self) -> str:
        return sensitivity.case_label(self.setup, self.method)


def case_of(run: RunRecord) -> Case:
    return Case(sensitivity.setup_of(run) or run.group.reading or "report", run.group.method)


def converged_after(run: RunRecord) -> int | None:
    """Generations evaluated until a genome scored >= the stop fitness (the report's "converged after"),
    None for a run that did not converge."""
    if run.metrics.get("converged", 0.0) < 0.5:
        return None
    best = run.curves["best_fitness"]
    hits = np.flatnonzero(best >= float(run.config.get("stop_fitness", STOP_FITNESS)))
    return int(hits[0]) + 1 if hits.size else int(run.metrics.get("generations", best.size))


def _num(x: float, digits: int = 2) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def _p(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.3g}"


def heldout_layouts(runs: list[RunRecord]) -> str:
    """How many held-out layouts the runs were scored on, as the runs logged it."""
    return " or ".join(sorted({r.config.get("evaluator.heldout_layouts", "?") for r in runs}))


def runs_table(cases: dict[Case, list[RunRecord]]) -> str:
    lines = [
        "| case | seed | generations | converged after | best training | held-out | code | command |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for case, runs in cases.items():
        for r in runs:
            after = converged_after(r)
            code = r.tags.get("git_commit", "unknown")[:8] + (
                " (dirty)" if r.tags.get("git_dirty") == "true" else ""
            )
            if r.tags.get("resumed_code"):
                code += f"; resumed: {r.tags['resumed_code']}"
            generations = int(r.metrics.get("generations", r.curves["best_fitness"].size))
            lines.append(
                f"| {case.label} | {r.seed} | {generations} "
                f"| {after if after is not None else 'no' if r.status == FINISHED else r.status.lower()} "
                f"| {_num(r.final_best)} | {_num(r.final_heldout)} "
                f"| `{code}` | `{r.tags.get('command', 'not recorded')}` |"
            )
    return "\n".join(lines) + "\n"


def summary_table(cases: dict[Case, list[RunRecord]], notes: Notes) -> str:
    """Table 13's experiment-1 row: the report's two columns, then neatm's cases, on both scores."""
    columns = [f"report {sensitivity.METHOD_NAMES[m]}" for m in ("neatm", "neat")] + [c.label for c in cases]
    stats = {}
    for case, runs in cases.items():
        for score in (TRAINING, HELDOUT):
            values = [r.score(score) for r in runs if not math.isnan(r.score(score))]
            s = summarise(values)
            if s.caveat:
                notes.add(f"{case.label}, {score} score: {s.caveat}")
            stats[case, score] = s
    lines = ["| | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    rows = [("runs", "runs", 0), ("max", "maximum", 2), ("min", "minimum", 2), ("mean", "mean", 2)]
    rows += [("std", "std", 2), ("shapiro_p", "shapiro_p", 3)]
    names = {
        "runs": "runs",
        "max": "max",
        "min": "min",
        "mean": "mean",
        "std": "sd",
        "shapiro_p": "Shapiro-Wilk p",
    }
    for score in (TRAINING, HELDOUT):
        for key, attr, digits in rows:
            report = [
                (str(REPORT[m][key]) if key == "runs" else _num(REPORT[m][key], digits))
                if score == TRAINING
                else "-"
                for m in ("neatm", "neat")
            ]
            ours = []
            for case in cases:
                value = getattr(stats[case, score], "n" if key == "runs" else attr)
                ours.append(str(value) if key == "runs" else _num(value, digits))
            lines.append(f"| {score} {names[key]} | " + " | ".join(report + ours) + " |")
    after = []
    for runs in cases.values():
        gens = [g for g in map(converged_after, runs) if g is not None]
        text = f"{statistics.median(gens):g} [{min(gens)}, {max(gens)}]" if gens else "none"
        after.append(f"{text} ({len(gens)} of {len(runs)} converged)")
    lines.append(
        f"| generations to convergence, median [range] | {REPORT_CONVERGENCE} | {REPORT_CONVERGENCE} | "
        + " | ".join(after)
        + " |"
    )
    return "\n".join(lines) + "\n"


def ttest_table(cases: dict[Case, list[RunRecord]], notes: Notes) -> str:
    lines = [
        "| set-up | score | NEAT-M runs | NEAT runs | mean NEAT-M | mean NEAT | Student's p | Welch's p |",
        "|---|---|---|---|---|---|---|---|",
        f"| report (table 14) | training | 10 | 10 | {REPORT['neatm']['mean']} | {REPORT['neat']['mean']} "
        f"| {REPORT_P} | - |",
    ]
    for setup in sorted({c.setup for c in cases}):
        a, b = cases.get(Case(setup, "neatm"), []), cases.get(Case(setup, "neat"), [])
        for score in (TRAINING, HELDOUT):
            xa = [r.score(score) for r in a if not math.isnan(r.score(score))]
            xb = [r.score(score) for r in b if not math.isnan(r.score(score))]
            t = t_tests(xa, xb)
            if t.caveat:
                notes.add(f"setup={setup}, {score}: {t.caveat}")
            mean_a, mean_b = (_num(float(np.mean(x))) if x else "n/a" for x in (xa, xb))
            lines.append(
                f"| {setup} | {score} | {len(xa)} | {len(xb)} | {mean_a} | {mean_b} | {_p(t.student_p)} "
                f"| {_p(t.welch_p)} |"
            )
    return "\n".join(lines) + "\n"


def against_report_table(cases: dict[Case, list[RunRecord]], notes: Notes) -> str:
    """Each case's training scores against the report's ten runs of the same method (table 13's mean, sd
    and n), and how many runs reached the stop fitness (every one of the report's: its minimum is above
    it) with Fisher's exact test on the counts."""
    lines = [
        "| case | runs | mean | report's mean | difference | Welch's p | finished runs that converged | "
        "report's | Fisher's p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for case, runs in cases.items():
        report = REPORT[case.method]
        values = [r.score(TRAINING) for r in runs if not math.isnan(r.score(TRAINING))]
        t = t_tests_against_summary(values, report["mean"], report["std"], report["runs"])
        if t.caveat:
            notes.add(f"{case.label} against the report: {t.caveat}")
        mean = float(np.mean(values)) if values else math.nan
        finished = [r for r in runs if r.status == FINISHED]  # a stopped run may still converge
        done = sum(converged_after(r) is not None for r in finished)
        going = f" (+{len(runs) - len(finished)} running)" if len(finished) < len(runs) else ""
        fisher = fisher_counts(done, len(finished), report["runs"], report["runs"])
        lines.append(
            f"| {case.label} | {len(values)} | {_num(mean)} | {_num(report['mean'])} | "
            f"{_num(mean - report['mean'])} | {_p(t.welch_p)} | {done} of {len(finished)}{going} | "
            f"{report['runs']} of {report['runs']} | {_p(fisher)} |"
        )
    return "\n".join(lines) + "\n"


AGAINST_CAVEAT = (
    "The report's side is its table 13 (mean, sd, 10 runs per method), so the test assumes its sd is the "
    "sample sd. Fisher's test counts only finished runs (a run stopped to be resumed may still converge), "
    "and its neatm side is capped at 40 generations where the report gives no cap: a run that did not "
    "converge by then might have later."
)


CAVEAT = (
    "With 3 runs per method a two-sided t-test has little power: only a difference of about three "
    "pooled standard deviations or more would come out significant at 0.05, so a p above 0.05 here says "
    "that these runs cannot tell the methods apart, not that the methods are alike; and with fewer than "
    f"{MIN_TTEST} runs in a sample there is no test at all. The report's own test had 10 runs per method."
)


def curve_figure(cases: dict[Case, list[RunRecord]], path: Path) -> None:
    """Figures 15-17 for this study: a panel per case, per run its best new child (solid, the report's
    curve) and its best so far (dashed), the stop fitness as a line."""
    fig = Figure(figsize=(4.2 * max(len(cases), 1), 3.6), layout="constrained")
    axes = fig.subplots(1, max(len(cases), 1), squeeze=False, sharey=True)[0]
    for ax, (case, runs) in zip(axes, cases.items(), strict=False):
        for r in runs:
            child, best = r.curves["best_new_child"], r.curves["best_so_far"]
            (line,) = ax.plot(np.arange(child.size), child, label=f"seed {r.seed}")
            ax.plot(np.arange(best.size), best, linestyle="--", color=line.get_color(), linewidth=1)
        ax.axhline(STOP_FITNESS, color="grey", linewidth=0.8, linestyle=":")
        ax.set_title(case.label)
        ax.set_xlabel("generation")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if ax.lines:
            ax.legend(fontsize=8)
    axes[0].set_ylabel("fitness: best new child (solid), best so far (dashed)", fontsize=8)
    axes[0].set_ylim(bottom=0)
    fig.savefig(path, dpi=110, bbox_inches="tight")


def sensitivity_section(client: MlflowClient, query: Query, runs: list[RunRecord], notes: Notes) -> str:
    ids = {r.run_id for r in runs}
    sweeps = " ".join(f"--sweep {s}" for s in query.sweeps)
    found = sensitivity.sensitivity_runs(client, query)
    rows = sensitivity.table(found, ids)
    if not rows:
        return (
            f"Not measured yet: `python -m analysis.sensitivity {sweeps}` scores the champions, then run "
            "this command again.\n"
        )
    checks = sensitivity.baselines(found)
    codes = ", ".join(
        sorted(
            {f"`{run.data.tags.get('git_commit', 'unknown')[:8]}`" for s, run in found.items() if s in ids}
        )
    )
    lines = [
        "Each run's final champion scored again, evaluation only: on its training layouts, on the run's "
        f"{heldout_layouts(runs)} held-out layouts, and on those held-out layouts with one switch flipped "
        "from its set-up's value to the other set-up's. Each cell: the mean change of the held-out score "
        "over the case's champions, +- its standard deviation, [min, max] and the number of champions; "
        "negative means the champion needs its own set-up's value.",
        "",
        f"Measured by `python -m analysis.sensitivity {sweeps}` (code {codes}; one `kind=sensitivity` run "
        "per champion in the same store, resumable).",
        "",
        sensitivity.markdown(rows),
        "Re-scoring check (each champion's re-scored training and held-out score against the ones its run "
        "logged):",
        "",
        "| run | training logged | re-scored | held-out logged | re-scored |",
        "|---|---|---|---|---|",
    ]
    for r in runs:
        b = checks.get(r.run_id)
        if b is None:
            notes.add(f"{r}: no sensitivity measured")
            continue
        again_t, again_h = b.get(TRAINING, math.nan), b.get(HELDOUT, math.nan)
        for logged, again, what in (
            (r.final_best, again_t, "training"),
            (r.final_heldout, again_h, "held-out"),
        ):
            if not math.isnan(again) and not math.isclose(logged, again, abs_tol=1e-9):
                notes.add(f"{r}: re-scored {what} {again:.4f} differs from the logged {logged:.4f}")
        lines.append(
            f"| {r} | {_num(r.final_best)} | {_num(again_t)} | {_num(r.final_heldout)} | {_num(again_h)} |"
        )
    return "\n".join(lines) + "\n"


def progress(runs: list[RunRecord]) -> str:
    """A line saying the study is still going, when it is (``--include-running``)."""
    going = [r for r in runs if r.status != FINISHED]
    if not going:
        return ""
    return (
        f"**In progress:** {len(going)} of these {len(runs)} runs are still running or stopped to be resumed "
        f"({', '.join(sorted({r.status for r in going}))}); their figures are their best so far, and their "
        "held-out score, where they have one, is the best genome's at the last generation scored on the "
        "held-out layouts (`evaluator.heldout_every`), not yet their final champion's.\n"
    )


def write(client: MlflowClient, query: Query, out: Path, uri: str) -> tuple[Path, Notes]:
    notes = Notes()
    runs = load_runs(client, query, notes)
    if not runs:
        raise AnalysisError(f"no usable training runs in {query}")
    cases: dict[Case, list[RunRecord]] = {}
    for r in sorted(runs, key=lambda r: (case_of(r).setup, case_of(r).method, int(r.seed or 0))):
        cases.setdefault(case_of(r), []).append(r)
    experiments = sorted({r.group.experiment for r in runs})
    figure = out.parent / "reproduction" / "fitness.png"
    figure.parent.mkdir(parents=True, exist_ok=True)
    curve_figure(cases, figure)
    command = "python -m analysis.reproduce " + " ".join(f"--sweep {s}" for s in query.sweeps)
    sections = [
        f"# Table 13 reproduced: {', '.join(experiments)}\n",
        f"Written by `{command} --out {out}` from the MLflow store `{uri}` on "
        f"{datetime.date.today().isoformat()} ({len(runs)} runs); do not edit by hand. The study's runs: "
        "`sweeps/reproduce_exp1.yaml`. The training score is a run's best fitness (the report's table 13); "
        f"the held-out score is its final best genome on {heldout_layouts(runs)} layouts evolution never saw "
        "(`evaluator.heldout_layouts`), which the report's protocol could not measure.\n",
        progress(runs),
        "## The runs\n",
        runs_table(cases),
        "## Table 13, the report beside neatm\n",
        summary_table(cases, notes),
        "## neatm against the report (table 13)\n",
        against_report_table(cases, notes),
        AGAINST_CAVEAT + "\n",
        "## Between the methods (table 14)\n",
        ttest_table(cases, notes),
        CAVEAT + "\n",
        "## Fitness curves (figures 15-17)\n",
        f"![fitness curves]({figure.relative_to(out.parent).as_posix()})\n",
        "## What each quirk does to a champion\n",
        sensitivity_section(client, query, runs, notes),
        notes.markdown().replace("# Notes", "## Notes", 1),
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(sections))
    return out, notes


def parse_args(argv: list[str] | None) -> tuple[argparse.Namespace, Query]:
    p = command_parser("analysis.reproduce", __doc__)
    p.add_argument(
        "--out",
        type=Path,
        default=Path("docs/reproduction.md"),
        help="the page (default docs/reproduction.md)",
    )
    p.add_argument(
        "--include-running", action="store_true", help="count runs still going, with their best so far"
    )
    args = p.parse_args(argv)
    try:
        query = Query(args.experiment, tuple(args.sweep) or (DEFAULT_SWEEP,), (), args.include_running)
    except AnalysisError as e:
        p.error(str(e))
    return args, query


def report(client: MlflowClient, args: argparse.Namespace, query: Query) -> str:
    out, notes = write(client, query, args.out, tracking_uri(args.tracking_uri))
    return f"{notes.markdown()}\nwrote {out} and {out.parent / 'reproduction' / 'fitness.png'}"


def main(argv: list[str] | None = None) -> int:
    return run_command(argv, parse_args, report)


if __name__ == "__main__":
    sys.exit(main())
