"""The MLflow side of a training run: one run per (experiment, method, seed), watched from the side.

The loop hands the tracker plain numbers and files; nothing in the evolution depends on it. Metrics of a
generation go out in one ``log_batch`` call (step = generation), so a run costs one store write per
generation, not one per metric. Names follow docs/INTERFACES.md "Tracking (MLflow)".
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from mlflow.entities import Metric, Param, RunStatus, RunTag
from mlflow.tracking import MlflowClient
from mlflow.utils.validation import MAX_METRICS_PER_BATCH, MAX_PARAM_VAL_LENGTH, MAX_PARAMS_TAGS_PER_BATCH

from .config import TrackingConfig, tracking_uri
from .store import ensure_experiment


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

    def start(self, tags: Mapping[str, str], params: Mapping[str, Any], run_name: str) -> str:
        """A new run with ``tags`` and the flattened ``params``; returns its id."""
        exp_id = ensure_experiment(self.client, self.config.experiment_name)
        run = self.client.create_run(exp_id, tags={k: str(v) for k, v in tags.items()}, run_name=run_name)
        self.run_id = run.info.run_id
        flat = [Param(k, v) for k, v in flatten(params).items()]
        for chunk in _chunks(flat, MAX_PARAMS_TAGS_PER_BATCH):
            self.client.log_batch(self.run_id, params=chunk)
        return self.run_id

    def reopen(self, run_id: str) -> None:
        """Continue an existing run (a resume): its status goes back to RUNNING."""
        self.client.get_run(run_id)  # a clear MLflow error for an unknown id, before any work
        self.run_id = run_id
        self.client.update_run(run_id, status=RunStatus.to_string(RunStatus.RUNNING))

    def logged_generations(self, key: str = "best_fitness") -> set[int]:
        """Steps already in the store for ``key`` (a resume logs only the generations missing there)."""
        return {m.step for m in self.client.get_metric_history(self._id(), key)}

    def log_metrics(self, metrics: Mapping[str, float], step: int) -> None:
        now = int(time.time() * 1000)
        batch = [Metric(k, float(v), now, step) for k, v in metrics.items()]
        for chunk in _chunks(batch, MAX_METRICS_PER_BATCH):
            self.client.log_batch(self._id(), metrics=chunk)

    def set_tags(self, tags: Mapping[str, str]) -> None:
        self.client.log_batch(self._id(), tags=[RunTag(k, str(v)) for k, v in tags.items()])

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.client.log_artifact(self._id(), str(path), artifact_path)

    def download_artifact(self, run_id: str, path: str, dst: str | Path) -> Path:
        return Path(self.client.download_artifacts(run_id, path, str(dst)))

    def finish(self, status: str = "FINISHED") -> None:
        if self.run_id is not None:
            self.client.set_terminated(self.run_id, status)

    def _id(self) -> str:
        if self.run_id is None:
            raise RuntimeError("the tracker has no run: call start() or reopen() first")
        return self.run_id
