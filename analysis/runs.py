"""Training runs read from the MLflow store, following the tracking contract in docs/INTERFACES.md.

Every run the analysis cannot use (still running, failed, untagged, without metrics, a repeated seed) is
left out with a note saying why, so a partly finished study is summarised rather than crashed on.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mlflow.entities import Run, ViewType
from mlflow.exceptions import MlflowException
from mlflow.tracking import MlflowClient

from neatm.sim.morphology import Morphology, MorphologyError
from neatm.track.config import DEFAULT_EXPERIMENT, TrackingConfig
from neatm.track.config import tracking_uri as configured_uri

#: The two scores tables 13/14 can be made of: the run's best training score, its held-out score.
TRAINING, HELDOUT = "training", "heldout"
#: Per-generation metrics the analysis reads (contract: step = generation, 0-based).
CURVE_METRICS = ("best_fitness", "best_new_child", "best_so_far", "coop_share", "best_coop_share")
MORPHOLOGY_ARTIFACT = "best/morphology.json"
REQUIRED_TAGS = ("experiment", "method")
#: Params that differ between the seeds of one study by design (the trainer logs its whole config).
PER_RUN_PARAMS = ("seed", "resume", "tracking.", "replay.")
FINISHED, RUNNING_STATES, FAILED_STATES = "FINISHED", {"RUNNING", "SCHEDULED"}, {"FAILED", "KILLED"}


class AnalysisError(ValueError):
    """The store or the request cannot be analysed (missing experiment, bad filter, no usable runs)."""


@dataclass
class Notes:
    """Everything the analysis left out or could not compute, in the order it was found."""

    lines: list[str] = field(default_factory=list)

    def add(self, line: str) -> None:
        if line not in self.lines:  # the same caveat found by two tables is said once
            self.lines.append(line)

    def markdown(self) -> str:
        body = "\n".join(f"- {line}" for line in self.lines) if self.lines else "- none"
        return f"# Notes\n\n{body}\n"


@dataclass(frozen=True)
class Group:
    """Runs of one method on one morphology in one experiment, in one world and protocol (a column of
    table 13 or 15): runs of the two readings are two samples, never pooled."""

    experiment: str
    method: str
    morphology: str
    #: The run's ``world`` and ``protocol`` tags (``report`` where a run has none, the trainer's default).
    world: str = "report"
    protocol: str = "report"

    @property
    def reading(self) -> str:
        """``""`` for the report's reading (the default), ``setup=original`` for the original's, else both."""
        if (self.world, self.protocol) == ("report", "report"):
            return ""
        if self.world == self.protocol:
            return f"setup={self.world}"
        return f"world={self.world}, protocol={self.protocol}"

    @property
    def label(self) -> str:
        # A fixed morphology given as a file shows as the file's stem ("exp2-best"), not its full path.
        reading = f", {self.reading}" if self.reading else ""
        return f"{self.method} ({Path(self.morphology).stem or '?'}{reading})"


@dataclass(frozen=True)
class RunRecord:
    run_id: str
    group: Group
    seed: str
    status: str
    start_time: int
    #: The run's best fitness over its generations (table 13's sample value).
    final_best: float
    #: metric name -> values indexed by generation, NaN where a generation was not logged.
    curves: dict[str, np.ndarray]
    #: The run's configuration as logged (MLflow params), less what differs between seeds by design.
    config: dict[str, str] = field(default_factory=dict)
    #: The run's last ``heldout_fitness`` (its final best genome on layouts evolution never saw); NaN
    #: for a run that logged none.
    final_heldout: float = math.nan
    #: The run's tags and the last value of each of its metrics (``converged``, ``generations``, ...).
    tags: dict[str, str] = field(default_factory=dict)
    metrics: dict[str, float] = field(default_factory=dict)

    def score(self, name: str) -> float:
        """``final_best`` (the training score, as the report's tables) or ``final_heldout``."""
        return self.final_heldout if name == HELDOUT else self.final_best

    def __str__(self) -> str:
        g = self.group
        return describe(self.run_id, g.experiment, g.method, g.morphology, self.seed)


def tracking_uri(explicit: str | None) -> str:
    """--tracking-uri, else MLFLOW_TRACKING_URI, else the default sqlite store: the trainer's rule."""
    return configured_uri(TrackingConfig(uri=explicit))


def open_store(explicit: str | None) -> MlflowClient:
    """The client both commands read with (artifact downloads without progress bars, to keep the
    report readable)."""
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    return MlflowClient(tracking_uri=tracking_uri(explicit))


@dataclass(frozen=True)
class Query:
    """Which training runs to read: one MLflow experiment, optionally some sweeps and methods."""

    experiment: str = DEFAULT_EXPERIMENT
    #: Runs tagged with any of these sweep ids (the report's table 15 sets the grid's Khepera runs beside
    #: the fixed-morphology sweep's); empty: every run.
    sweeps: tuple[str, ...] = ()
    #: Only these methods; empty: every method.
    methods: tuple[str, ...] = ()
    #: Count runs still going, and runs stopped to be resumed (KILLED), with their best so far.
    include_running: bool = False

    def __post_init__(self) -> None:
        for sweep in self.sweeps:
            if not sweep or "'" in sweep or '"' in sweep:
                raise AnalysisError(f"sweep id {sweep!r}: must be non-empty and without quotes")

    def filters(self) -> list[str]:
        return [f"tags.sweep = '{s}'" for s in self.sweeps] or [""]

    def __str__(self) -> str:
        parts = [f"MLflow experiment {self.experiment!r}"]
        if self.sweeps:
            parts.append("sweep " + " or ".join(map(repr, self.sweeps)))
        if self.methods:
            parts.append("method " + " or ".join(self.methods))
        return ", ".join(parts)


def command_parser(module: str, doc: str) -> argparse.ArgumentParser:
    """An analysis command's parser: ``python -m MODULE``, described by its docstring's first sentence
    after the colon, with the options every analysis command shares."""
    p = argparse.ArgumentParser(
        prog=f"python -m {module}", description=doc.split("\n\n")[0].split(": ", 1)[1]
    )
    add_query_arguments(p)
    return p


def add_query_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every analysis command shares: which store, which MLflow experiment, which sweeps."""
    parser.add_argument(
        "--tracking-uri", help="MLflow store (default: $MLFLOW_TRACKING_URI, else sqlite:///mlflow.db)"
    )
    parser.add_argument(
        "--experiment", default=DEFAULT_EXPERIMENT, help="MLflow experiment name (default: neatm)"
    )
    parser.add_argument(
        "--sweep", action="append", default=[], help="only runs with this sweep tag (repeatable: any of them)"
    )


def run_command(
    argv: list[str] | None,
    parse_args: Callable[[list[str] | None], tuple[argparse.Namespace, Query]],
    work: Callable[[MlflowClient, argparse.Namespace, Query], str],
) -> int:
    """An analysis command's ``main``: parse, open the store, ``work`` and print its report (exit status
    0); an AnalysisError is one line on stderr (exit status 1)."""
    args, query = parse_args(argv)
    client = open_store(args.tracking_uri)
    try:
        report = work(client, args, query)
    except AnalysisError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(report)
    return 0


def find_experiment(client: MlflowClient, name: str) -> str:
    """The id of the existing experiment ``name``; an AnalysisError naming those the store has if it is
    missing (a reader never creates one, unlike the writer's ``neatm.track.store.ensure_experiment``)."""
    exp = client.get_experiment_by_name(name)
    if exp is None:
        known = sorted(e.name for e in client.search_experiments())
        raise AnalysisError(f"MLflow experiment {name!r} does not exist in this store; it has {known}")
    return exp.experiment_id


def search_all(client: MlflowClient, exp_id: str, filter_string: str) -> list[Run]:
    runs, token = [], None
    while True:
        page = client.search_runs(
            [exp_id], filter_string, run_view_type=ViewType.ACTIVE_ONLY, max_results=1000, page_token=token
        )
        runs.extend(page)
        token = page.token
        if not token:
            return runs


def curve(client: MlflowClient, run_id: str, key: str) -> np.ndarray:
    """One metric's history by generation; a generation logged twice (a resumed run) keeps its last value."""
    history = sorted(client.get_metric_history(run_id, key), key=lambda m: (m.step, m.timestamp))
    if not history:
        return np.empty(0)
    values = np.full(max(m.step for m in history) + 1, np.nan)
    for m in history:
        values[m.step] = m.value
    return values


def describe(run_id: str, experiment: str, method: str, morphology: str, seed: str) -> str:
    return f"run {run_id[:8]} ({experiment or '?'}/{method or '?'}/{morphology or '?'}, seed {seed or '?'})"


def _short(run: Run) -> str:
    tags = run.data.tags
    return describe(
        run.info.run_id, *(tags.get(k, "") for k in ("experiment", "method", "morphology", "seed"))
    )


def load_runs(client: MlflowClient, query: Query, notes: Notes | None = None) -> list[RunRecord]:
    """The usable training runs a query selects (analysis runs of our own are skipped)."""
    notes = notes if notes is not None else Notes()
    exp_id = find_experiment(client, query.experiment)
    records = []
    # One search per sweep: each run carries one sweep tag, so the searches do not overlap.
    for run in (r for f in query.filters() for r in search_all(client, exp_id, f)):
        tags, status = run.data.tags, run.info.status
        if tags.get("kind"):  # an analysis of ours (kind=analysis, kind=sensitivity), not a training run
            continue
        missing = [k for k in REQUIRED_TAGS if not tags.get(k)]
        if missing:
            notes.add(f"{_short(run)}: left out, no {'/'.join(missing)} tag")
            continue
        if status in FAILED_STATES and not (query.include_running and status == "KILLED"):
            notes.add(f"{_short(run)}: left out, status {status}")
            continue
        if query.methods and tags["method"] not in query.methods:
            continue
        if status in RUNNING_STATES and not query.include_running:
            notes.add(f"{_short(run)}: left out, still {status} (use --include-running for its best so far)")
            continue
        curves = {key: curve(client, run.info.run_id, key) for key in CURVE_METRICS}
        final = run.data.metrics.get("final_best_fitness")
        best = curves["best_fitness"]
        if final is None:
            if not np.isfinite(best).any():
                notes.add(f"{_short(run)}: left out, no final_best_fitness and no best_fitness history")
                continue
            final = float(np.nanmax(best))
            notes.add(
                f"{_short(run)}: status {status}, no final_best_fitness; using the best of its "
                f"{best.size} logged generations ({final:.2f})"
            )
        records.append(
            RunRecord(
                run_id=run.info.run_id,
                group=Group(
                    tags["experiment"],
                    tags["method"],
                    tags.get("morphology", ""),
                    tags.get("world") or "report",
                    tags.get("protocol") or "report",
                ),
                seed=tags.get("seed", ""),
                status=status,
                start_time=run.info.start_time or 0,
                final_best=float(final),
                curves=curves,
                config={k: v for k, v in run.data.params.items() if not k.startswith(PER_RUN_PARAMS)},
                final_heldout=float(run.data.metrics.get("heldout_fitness", math.nan)),
                tags=dict(tags),
                metrics=dict(run.data.metrics),
            )
        )
    records = _latest_per_seed(records, notes)
    _note_mixed_configs(records, notes)
    return records


def config_differences(runs: Iterable[RunRecord]) -> dict[str, list[str]]:
    """Config keys whose value is not the same in every run (a missing key counts as a value)."""
    runs = list(runs)
    keys = sorted({k for r in runs for k in r.config})
    values = {k: sorted({r.config.get(k, "<unset>") for r in runs}) for k in keys}
    return {k: v for k, v in values.items() if len(v) > 1}


def _note_mixed_configs(records: list[RunRecord], notes: Notes) -> None:
    """A group pooling runs of different configs (e.g. a scale file edited mid-sweep) is not one sample."""
    for g, runs in by_group(records).items():
        differing = config_differences(runs)
        if differing:
            shown = "; ".join(f"{k} {v}" for k, v in list(differing.items())[:4])
            more = f" (+{len(differing) - 4} more)" if len(differing) > 4 else ""
            notes.add(f"{g.experiment}/{g.label}: runs with different configs are pooled: {shown}{more}")


def _latest_per_seed(records: list[RunRecord], notes: Notes) -> list[RunRecord]:
    """A seed run twice (a restart) would count twice in the statistics: keep its latest run."""
    latest: dict[tuple[Group, str], RunRecord] = {}
    for r in sorted(records, key=lambda r: r.start_time):
        key = (r.group, r.seed or r.run_id)  # an untagged seed cannot be a repeat
        if key in latest:
            notes.add(f"{latest[key]}: left out, superseded by the later run {r.run_id[:8]} of the same seed")
        latest[key] = r
    return sorted(latest.values(), key=lambda r: (r.group.experiment, r.group.label, r.seed, r.run_id))


def by_group(records: Iterable[RunRecord]) -> dict[Group, list[RunRecord]]:
    groups: dict[Group, list[RunRecord]] = {}
    for r in sorted(records, key=lambda r: (r.group.experiment, r.group.label)):
        groups.setdefault(r.group, []).append(r)
    return groups


def best_run(runs: Iterable[RunRecord]) -> RunRecord:
    return max(runs, key=lambda r: r.final_best)


def fetch_morphology(client: MlflowClient, run: RunRecord, notes: Notes) -> Morphology | None:
    """The best morphology a training run logged, validated; None (with a note) when it has none."""
    with tempfile.TemporaryDirectory() as tmp:
        try:
            local = client.download_artifacts(run.run_id, MORPHOLOGY_ARTIFACT, tmp)
            return Morphology.load(local)
        except (MlflowException, OSError, MorphologyError) as e:
            notes.add(f"{run}: no usable {MORPHOLOGY_ARTIFACT} ({str(e).splitlines()[0]})")
            return None
