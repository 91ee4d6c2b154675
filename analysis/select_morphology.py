"""``python -m analysis.select_morphology``: the best NEAT-M morphology of one experiment's runs, written
as the morphology file a fixed-morphology sweep loads (section 4.3.2: "taken from the highest performing
agents in experiment 2 and 3").

The best run is the NEAT-M run with the highest best fitness; if its morphology artifact is missing or
invalid, the next best run's is taken, and the output says so.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass, replace
from pathlib import Path

from mlflow.tracking import MlflowClient

from analysis.runs import (
    DEFAULT_EXPERIMENT,
    AnalysisError,
    Notes,
    RunRecord,
    fetch_morphology,
    load_runs,
    tracking_uri,
)
from neatm.sim.morphology import Morphology

NEATM = "neatm"


@dataclass(frozen=True)
class Selection:
    morphology: Morphology
    run: RunRecord
    notes: Notes


def select(
    client: MlflowClient,
    case: str,
    experiment: str = DEFAULT_EXPERIMENT,
    sweep: str | None = None,
    name: str | None = None,
) -> Selection:
    notes = Notes()
    runs = [
        r
        for r in load_runs(client, experiment, sweep, notes=notes)
        if r.group.experiment == case and r.group.method == NEATM
    ]
    if not runs:
        raise AnalysisError(
            f"no usable {NEATM} runs of {case!r} in MLflow experiment {experiment!r}"
            + (f", sweep {sweep!r}" if sweep else "")
            + "".join(f"\n  {line}" for line in notes.lines)
        )
    for run in sorted(runs, key=lambda r: r.final_best, reverse=True):
        morphology = fetch_morphology(client, run, notes)
        if morphology is not None:
            return Selection(replace(morphology, name=name or f"{case}-best"), run, notes)
    raise AnalysisError(
        f"none of the {len(runs)} {NEATM} runs of {case!r} has a usable morphology artifact"
        + "".join(f"\n  {line}" for line in notes.lines)
    )


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="python -m analysis.select_morphology", description=__doc__.split("\n\n")[0]
    )
    p.add_argument(
        "--case", required=True, help="the report's experiment, the runs' experiment tag (e.g. exp2)"
    )
    p.add_argument("--out", type=Path, required=True, help="morphology JSON file to write")
    p.add_argument(
        "--tracking-uri", help="MLflow store (default: $MLFLOW_TRACKING_URI or sqlite:///mlflow.db)"
    )
    p.add_argument("--experiment", default=DEFAULT_EXPERIMENT, help="MLflow experiment name (default: neatm)")
    p.add_argument("--sweep", help="only runs tagged with this sweep id")
    p.add_argument("--name", help="the morphology's name in the file (default: <case>-best)")
    args = p.parse_args(argv)
    if args.out.is_dir():
        p.error(f"--out {args.out} is a folder; give the path of the JSON file to write")
    if not args.out.parent.is_dir():
        p.error(f"--out {args.out}: folder {args.out.parent} does not exist")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # keep the report readable
    client = MlflowClient(tracking_uri=tracking_uri(args.tracking_uri))
    try:
        sel = select(client, args.case, args.experiment, args.sweep, args.name)
    except AnalysisError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    sel.morphology.save(args.out)
    r = sel.run
    print(
        f"wrote {args.out}: morphology {sel.morphology.name!r} with {len(sel.morphology.sensors)} sensors "
        f"from run {r.run_id} ({r.group.experiment}, seed {r.seed or '?'}, best fitness {r.final_best:.2f})"
    )
    print(sel.notes.markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())
