"""TrackingConfig: where a training run records itself (MLflow), and how the run is named."""

from __future__ import annotations

import os
from dataclasses import dataclass

#: The embedded store: one sqlite file beside the run's working directory, artifacts in ./mlruns; no
#: server needed (documented default, docs/INTERFACES.md "Tracking").
DEFAULT_TRACKING_URI = "sqlite:///mlflow.db"
DEFAULT_EXPERIMENT = "neatm"


@dataclass
class TrackingConfig:
    #: False runs without MLflow (checkpoints and local artifacts are still written).
    enabled: bool = True
    #: Tracking URI; None means ``MLFLOW_TRACKING_URI`` if set, else ``sqlite:///mlflow.db``.
    uri: str | None = None
    #: The MLflow experiment (one per study, contract default ``neatm``).
    experiment_name: str = DEFAULT_EXPERIMENT
    #: The ``sweep`` tag; None means the Hydra sweep directory in a multirun, no tag in a single run.
    sweep: str | None = None
    #: The run's display name; None means ``<experiment>-<method>-s<seed>``.
    run_name: str | None = None

    def __post_init__(self) -> None:
        if not self.experiment_name.strip():
            raise ValueError("tracking.experiment_name must not be empty")
        if self.uri is not None and not self.uri.strip():
            raise ValueError("tracking.uri must be a tracking URI or null")


def tracking_uri(config: TrackingConfig) -> str:
    """The config's URI, else ``MLFLOW_TRACKING_URI``, else the embedded sqlite store."""
    return config.uri or os.environ.get("MLFLOW_TRACKING_URI") or DEFAULT_TRACKING_URI
