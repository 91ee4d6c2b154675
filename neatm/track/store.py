"""The MLflow store: created once before a sweep's jobs start, the study's experiment found in it and
described for the UI, and the address a researcher opens it at.

Creating a sqlite store runs MLflow's schema migrations; parallel jobs racing to do that on a fresh file
fail, so a multirun creates it first (``PrepareStore``, a Hydra callback in conf/config.yaml). Once it
exists, parallel jobs share it safely: MLflow (3.x, ``mlflow/store/db/utils.py``) opens every sqlite
session with ``PRAGMA busy_timeout = 20000``, so a writer waits up to 20 s for another's lock instead
of failing with "database is locked" (tests/cluster runs two jobs at once on one file).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any
from urllib.parse import quote

from hydra.experimental.callback import Callback
from mlflow.tracking import MlflowClient
from omegaconf import DictConfig

from .config import DEFAULT_EXPERIMENT, TrackingConfig, tracking_uri

#: Where ``python -m neatm.ui`` serves a local store (MLflow's own default port).
UI_HOST, UI_PORT = "127.0.0.1", 5000

#: The saved runs-table view every neatm experiment carries (``mlflow.sharedViewState.<key>``, the form
#: the UI's "Share" button stores): the columns a researcher compares runs by, in this order, best run
#: first. A fresh browser shows only source, model and dataset columns, none of which a neatm run has.
VIEW_KEY = "neatm-runs"
VIEW_COLUMNS = (
    "tags.`experiment`",
    "tags.`method`",
    "tags.`morphology`",
    "tags.`seed`",
    "metrics.`best_so_far`",
    "metrics.`best_fitness`",
    "metrics.`heldout_fitness`",
    "metrics.`generations`",
    "metrics.`converged`",
    "tags.`world`",
    "tags.`protocol`",
    "attributes.`Version`",
    "tags.`git_dirty`",
)
VIEW_ORDER = "metrics.`best_so_far`"


def _experiment_tags(name: str) -> dict[str, str]:
    view = {
        "selectedColumns": list(VIEW_COLUMNS),
        "columnOrder": list(VIEW_COLUMNS),
        "orderByKey": VIEW_ORDER,
        "orderByAsc": False,
        "runsHiddenMode": "SHOW_ALL",
    }
    return {
        # MLflow 3's UI opens an experiment of this kind as model training, not GenAI (older UIs read it;
        # 3.18 decides from the URL's workflowType, see ui_url).
        "mlflow.experimentKind": "custom_model_development",
        "mlflow.note.content": (
            f"neatm study `{name}`: one run per experiment, method, morphology and seed; step = generation."
        ),
        f"mlflow.sharedViewState.{VIEW_KEY}": json.dumps(view),
    }


def ensure_experiment(client: MlflowClient, name: str) -> str:
    """The id of experiment ``name``, created if it does not exist (and restored if it was deleted),
    with the tags that make the UI open it as training runs."""
    experiment = client.get_experiment_by_name(name)
    if experiment is None:
        try:
            client.create_experiment(name, tags=_experiment_tags(name))
        except Exception:
            if client.get_experiment_by_name(name) is None:  # else another job created it meanwhile
                raise
        experiment = client.get_experiment_by_name(name)
    if experiment.lifecycle_stage == "deleted":
        client.restore_experiment(experiment.experiment_id)
    for key, value in _experiment_tags(name).items():  # a store from before these tags gets them
        if experiment.tags.get(key) != value:
            client.set_experiment_tag(experiment.experiment_id, key, value)
    return experiment.experiment_id


def ui_url(uri: str, experiment: str | None, run: str | None = None) -> str:
    """The runs table of ``experiment`` (an id), or one ``run`` of it, in the MLflow UI: on the tracking
    server itself when ``uri`` is one, else where ``python -m neatm.ui`` serves the store.

    ``workflowType=machine_learning`` is what makes MLflow 3.18 show training runs (a fresh browser
    opens the GenAI view, whatever the experiment's kind); ``viewStateShareKey`` the experiment's saved
    columns and order, read only on the runs page itself (``#/experiments/<id>`` redirects there
    without it).
    """
    base = uri.rstrip("/") if uri.startswith(("http://", "https://")) else f"http://{UI_HOST}:{UI_PORT}"
    mode = "workflowType=machine_learning"
    if experiment is None:
        return f"{base}/#/experiments?{mode}"
    if run is not None:
        return f"{base}/#/experiments/{experiment}/runs/{run}?{mode}"
    return f"{base}/#/experiments/{experiment}/runs?{mode}&viewStateShareKey={quote(VIEW_KEY)}"


def ui_hint(uri: str, experiment: str | None, run: str | None = None) -> str:
    """What to run and open to see the runs (and ``run``): the URL alone on a server, else the command
    first."""
    where = ui_url(uri, experiment) + (f" (this run: {ui_url(uri, experiment, run)})" if run else "")
    if uri.startswith(("http://", "https://")):
        return f"open {where}"
    store = "" if uri == tracking_uri(TrackingConfig()) else f" --store {uri}"
    return f"browse with `python -m neatm.ui{store}`, then {where}"


def store_exists(uri: str) -> bool:
    """False for a sqlite store whose file is missing (opening it would create an empty one)."""
    if not uri.startswith("sqlite:///"):
        return True
    path = uri.removeprefix("sqlite:///").split("?", 1)[0]
    return path == ":memory:" or Path(path).exists()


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
