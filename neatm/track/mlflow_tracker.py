"""The MLflow side of a training run: one run per (experiment, method, seed), watched from the side.

The loop hands the tracker plain numbers and files; nothing in the evolution depends on it. Metrics of a
generation go out in one ``log_batch`` call (step = generation), so a run costs one store write per
generation, not one per metric. Names follow docs/INTERFACES.md "Tracking (MLflow)". A run also
carries what a researcher needs to tell runs apart in the UI: a description made of its tags, and the
code version (git commit, dirty flag).
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from mlflow.entities import Metric, Param, RunStatus
from mlflow.tracking import MlflowClient
from mlflow.utils.validation import MAX_METRICS_PER_BATCH, MAX_PARAM_VAL_LENGTH, MAX_PARAMS_TAGS_PER_BATCH

import neatm
from neatm.checkpoint import FILENAME, Checkpoint, CheckpointError

from .config import TrackingConfig, tracking_uri
from .store import ensure_experiment, ui_hint

#: The tag listing each resume that ran other code than the run had: "generation N: <commit>; ...".
RESUMED_CODE = "resumed_code"

#: A checkpoint is uploaded twice, here and then to ``CHECKPOINT_DIR``: a kill during either copy leaves
#: the other whole, and a resume reads the newest readable one (``load_checkpoint``).
CHECKPOINT_DIR, CHECKPOINT_BACKUP = "checkpoint", "checkpoint/backup"


def flatten(tree: Any, prefix: str = "") -> dict[str, str]:
    """A nested dict/list config as ``{"a.b.0.c": "value"}``, the form MLflow params take."""
    if isinstance(tree, Mapping):
        items: Iterable[tuple[Any, Any]] = tree.items()
    elif isinstance(tree, (list, tuple)):
        items = enumerate(tree)
    else:
        return {prefix: str(tree)[:MAX_PARAM_VAL_LENGTH]}
    out: dict[str, str] = {}
    for key, value in items:
        out.update(flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    return out


def code_version() -> dict[str, str]:
    """``git_commit`` and ``git_dirty`` (tracked files changed) of the checkout neatm runs from, and
    MLflow's own commit tag, which the UI shows as the run's version; "unknown" outside a checkout."""
    root = Path(neatm.__file__).resolve().parent.parent

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip()

    top = git("rev-parse", "--show-toplevel")
    commit = git("rev-parse", "HEAD") if top and Path(top).resolve() == root else None
    status = git("status", "--porcelain", "--untracked-files=no") if commit else None
    if commit is None or status is None:  # an installed copy, or a folder that is not neatm's checkout
        return {"git_commit": "unknown", "git_dirty": "unknown"}
    return {"git_commit": commit, "git_dirty": str(bool(status)).lower(), "mlflow.source.git.commit": commit}


def describe(tags: Mapping[str, str]) -> str:
    """The run's description in the UI (its ``mlflow.note.content``), from its tags."""
    text = (
        f"**{tags.get('experiment')} x {tags.get('method')}**, morphology `{tags.get('morphology')}`, "
        f"world `{tags.get('world')}`, protocol `{tags.get('protocol')}`, seed {tags.get('seed')}; "
        f"scale `{tags.get('scale')}`"
    )
    if tags.get("sweep"):
        text += f", sweep `{tags['sweep']}`"
    return f"{text}. Code {_code(tags)}."


def _code(version: Mapping[str, str]) -> str:
    """A code version as a reader sees it: the commit's first 12 digits, and whether it had changes."""
    dirty = {"true": " (with uncommitted changes)", "false": ""}.get(version.get("git_dirty", ""), "")
    return f"{version.get('git_commit', 'unknown')[:12]}{dirty}"


def _chunks(items: list, size: int) -> Iterable[list]:
    for i in range(0, len(items), size):
        yield items[i : i + size]


class MlflowTracker:
    """Writes one training run into an MLflow store."""

    def __init__(self, config: TrackingConfig):
        self.uri = tracking_uri(config)
        self.config = config
        self.client = MlflowClient(self.uri)
        self.run_id: str | None = None
        self.experiment_id: str | None = None

    def start(self, tags: Mapping[str, str], params: Mapping[str, Any], run_name: str) -> str:
        """A new run with ``tags`` (plus the code version and a description made of them) and the
        flattened ``params``; returns its id."""
        self.experiment_id = ensure_experiment(self.client, self.config.experiment_name)
        tags = {**{k: str(v) for k, v in tags.items()}, **code_version()}
        tags["mlflow.note.content"] = describe(tags)
        run = self.client.create_run(self.experiment_id, tags=tags, run_name=run_name)
        self.run_id = run.info.run_id
        flat = [Param(k, v) for k, v in flatten(params).items()]
        for chunk in _chunks(flat, MAX_PARAMS_TAGS_PER_BATCH):
            self.client.log_batch(self.run_id, params=chunk)
        return self.run_id

    def reopen(self, run_id: str, generation: int) -> None:
        """Continue an existing run (a resume) at ``generation``: its status goes back to RUNNING. Code
        other than the version that last wrote the run (another commit, or uncommitted changes) is added
        to its ``resumed_code`` tag and its description, so that the run shows every version that wrote
        it; ``git_commit`` stays the version it started with."""
        run = self.client.get_run(run_id)  # a clear MLflow error for an unknown id, before any work
        self.run_id, self.experiment_id = run_id, run.info.experiment_id
        tags, now = run.data.tags, code_version()
        entries = [e for e in tags.get(RESUMED_CODE, "").split("; ") if e]
        last = entries[-1].split(": ", 1)[1] if entries else _code(tags)
        if _code(now) != last:
            entries.append(f"generation {generation}: {_code(now)}")
            note = tags.get("mlflow.note.content", describe(tags))
            note += f" Resumed at generation {generation} with code {_code(now)}."
            self.client.set_tag(run_id, RESUMED_CODE, "; ".join(entries))
            self.client.set_tag(run_id, "mlflow.note.content", note)
        self.client.update_run(run_id, status=RunStatus.to_string(RunStatus.RUNNING))

    def logged_generations(self, key: str = "best_fitness") -> set[int]:
        """Steps already in the store for ``key`` (a resume logs only the generations missing there)."""
        return {m.step for m in self.client.get_metric_history(self._id(), key)}

    def log_metrics(self, metrics: Mapping[str, float], step: int) -> None:
        now = int(time.time() * 1000)
        batch = [Metric(k, float(v), now, step) for k, v in metrics.items()]
        for chunk in _chunks(batch, MAX_METRICS_PER_BATCH):
            self.client.log_batch(self._id(), metrics=chunk)

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.client.log_artifact(self._id(), str(path), artifact_path)

    def log_checkpoint(self, path: str | Path) -> None:
        """Upload the checkpoint file at ``path`` to both of its places, one after the other."""
        for folder in (CHECKPOINT_DIR, CHECKPOINT_BACKUP):
            self.log_artifact(path, folder)

    def load_checkpoint(self, run_id: str) -> Checkpoint:
        """The newest whole checkpoint of run ``run_id``: a copy cut short by a kill is skipped."""
        found: list[Checkpoint] = []
        problems: list[str] = []
        with tempfile.TemporaryDirectory() as tmp:
            for n, folder in enumerate((CHECKPOINT_DIR, CHECKPOINT_BACKUP)):
                dst = Path(tmp, str(n))
                dst.mkdir()
                try:
                    local = self.client.download_artifacts(run_id, f"{folder}/{FILENAME}", str(dst))
                    found.append(Checkpoint.load(local))
                except CheckpointError as e:
                    problems.append(str(e))
                except Exception as e:  # MLflow's errors for a missing artifact or run vary by store
                    problems.append(f"{folder}/{FILENAME}: {type(e).__name__}: {e}")
        if not found:
            raise CheckpointError(f"MLflow run {run_id} has no readable checkpoint artifact: {problems[0]}")
        return max(found, key=lambda c: c.generation)

    def ui_hint(self, with_run: bool = False) -> str:
        """How to see this run's experiment (and, ``with_run``, the run) in the MLflow UI: a command and
        the URL, or the URL on a tracking server."""
        return ui_hint(self.uri, self.experiment_id, self.run_id if with_run else None)

    def finish(self, status: str = "FINISHED") -> None:
        if self.run_id is not None:
            self.client.set_terminated(self.run_id, status)

    def _id(self) -> str:
        if self.run_id is None:
            raise RuntimeError("the tracker has no run: call start() or reopen() first")
        return self.run_id
