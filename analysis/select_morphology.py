"""``python -m analysis.select_morphology``: the best NEAT-M morphology of one experiment's runs, written
as the morphology file a fixed-morphology sweep loads (section 4.3.2: "taken from the highest performing
agents in experiment 2 and 3").

The best run is the NEAT-M run with the highest best fitness; if its morphology artifact is missing or
invalid, the next best run's is taken, and the output says so.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, replace
from pathlib import Path

from mlflow.tracking import MlflowClient

from analysis.runs import (
    AnalysisError,
    Notes,
    Query,
    RunRecord,
    add_query_arguments,
    fetch_morphology,
    load_runs,
    run_command,
)
from neatm.morph.population import Method
from neatm.sim.morphology import Morphology

NEATM = Method.NEATM.value


@dataclass(frozen=True)
class Selection:
    morphology: Morphology
    run: RunRecord
    notes: Notes


def select(client: MlflowClient, case: str, query: Query, name: str | None = None) -> Selection:
    """The best NEAT-M morphology among the runs of ``case`` (an experiment tag) that ``query`` selects."""
    notes = Notes()
    query = replace(query, methods=(NEATM,))
    runs = [r for r in load_runs(client, query, notes) if r.group.experiment == case]
    if not runs:
        raise AnalysisError(
            f"no usable {NEATM} runs of {case!r} in {query}" + "".join(f"\n  {line}" for line in notes.lines)
        )
    for run in sorted(runs, key=lambda r: r.final_best, reverse=True):
        morphology = fetch_morphology(client, run, notes)
        if morphology is not None:
            return Selection(replace(morphology, name=name or f"{case}-best"), run, notes)
    raise AnalysisError(
        f"none of the {len(runs)} {NEATM} runs of {case!r} has a usable morphology artifact"
        + "".join(f"\n  {line}" for line in notes.lines)
    )


def parse_args(argv: list[str] | None) -> tuple[argparse.Namespace, Query]:
    p = argparse.ArgumentParser(
        prog="python -m analysis.select_morphology", description=__doc__.split("\n\n")[0].split(": ", 1)[1]
    )
    p.add_argument(
        "--case", required=True, help="the report's experiment, the runs' experiment tag (e.g. exp2)"
    )
    p.add_argument("--out", type=Path, required=True, help="morphology JSON file to write")
    add_query_arguments(p)
    p.add_argument("--name", help="the morphology's name in the file (default: <case>-best)")
    args = p.parse_args(argv)
    if args.out.is_dir():
        p.error(f"--out {args.out} is a folder; give the path of the JSON file to write")
    if not args.out.parent.is_dir():
        p.error(f"--out {args.out}: folder {args.out.parent} does not exist")
    try:
        query = Query(args.experiment, tuple(args.sweep))
    except AnalysisError as e:
        p.error(str(e))
    return args, query


def write_selection(client: MlflowClient, args: argparse.Namespace, query: Query) -> str:
    sel = select(client, args.case, query, args.name)
    sel.morphology.save(args.out)
    r = sel.run
    return (
        f"wrote {args.out}: morphology {sel.morphology.name!r} with {len(sel.morphology.sensors)} sensors "
        f"from run {r.run_id} ({r.group.experiment}, seed {r.seed or '?'}, best fitness {r.final_best:.2f})\n"
        f"{sel.notes.markdown()}"
    )


def main(argv: list[str] | None = None) -> int:
    return run_command(argv, parse_args, write_selection)


if __name__ == "__main__":
    sys.exit(main())
