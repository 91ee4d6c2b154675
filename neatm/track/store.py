"""The MLflow store: created once before a sweep's jobs start, and the study's experiment found in it.

Creating a sqlite store runs MLflow's schema migrations; parallel jobs racing to do that on a fresh file
fail, so a multirun creates it first (``PrepareStore``, a Hydra callback in conf/config.yaml).
"""

from __future__ import annotations

from typing import Any

from hydra.experimental.callback import Callback
from mlflow.tracking import MlflowClient
from omegaconf import DictConfig

from .config import DEFAULT_EXPERIMENT, TrackingConfig, tracking_uri


def ensure_experiment(client: MlflowClient, name: str) -> str:
    """The id of experiment ``name``, created if it does not exist (and restored if it was deleted): what
    a writer needs. A reader looks it up without creating it (``analysis.runs.find_experiment``)."""
    experiment = client.get_experiment_by_name(name)
    if experiment is None:
        try:
            return client.create_experiment(name)
        except Exception:
            # Another job created it between the lookup and the create.
            experiment = client.get_experiment_by_name(name)
            if experiment is None:
                raise
    if experiment.lifecycle_stage == "deleted":
        client.restore_experiment(experiment.experiment_id)
    return experiment.experiment_id


def prepare_store(config: TrackingConfig) -> str:
    """Create the store (schema included) and the experiment; returns the experiment id."""
    return ensure_experiment(MlflowClient(tracking_uri(config)), config.experiment_name)


class PrepareStore(Callback):
    """Hydra callback: before a multirun's first job, create the tracking store and experiment."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        tracking = config.get("tracking")
        if tracking is None or not tracking.get("enabled", True):
            return
        prepare_store(
            TrackingConfig(
                uri=tracking.get("uri"),
                experiment_name=tracking.get("experiment_name", DEFAULT_EXPERIMENT),
            )
        )
