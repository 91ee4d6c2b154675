"""The MLflow side: the store made once before a sweep, params in batches, generations as steps."""

from __future__ import annotations

from mlflow.tracking import MlflowClient
from omegaconf import OmegaConf

from neatm.track import MlflowTracker, PrepareStore, TrackingConfig, flatten, tracking_uri


def test_flatten_nested_config():
    assert flatten({"a": {"b": 1, "c": [{"d": True}, 2.5]}, "e": None}) == {
        "a.b": "1",
        "a.c.0.d": "True",
        "a.c.1": "2.5",
        "e": "None",
    }


def test_uri_precedence(monkeypatch):
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    assert tracking_uri(TrackingConfig()) == "sqlite:///mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:///env.db")
    assert tracking_uri(TrackingConfig()) == "sqlite:///env.db"
    assert tracking_uri(TrackingConfig(uri="http://host:5000")) == "http://host:5000"


def test_prepare_store_callback_and_tracker(in_tmp):
    uri = f"sqlite:///{in_tmp}/store.db"
    config = OmegaConf.create({"tracking": {"enabled": True, "uri": uri, "experiment_name": "study"}})
    PrepareStore().on_multirun_start(config)
    client = MlflowClient(uri)
    assert client.get_experiment_by_name("study") is not None

    tracker = MlflowTracker(TrackingConfig(uri=uri, experiment_name="study"))
    params = {f"group{i}": {"value": i} for i in range(250)}  # more than one log_batch's 100 params
    run_id = tracker.start({"experiment": "exp2"}, params, run_name="r")
    for generation in range(3):
        tracker.log_metrics({"best_fitness": float(generation), "mean_fitness": 0.5}, step=generation)
    tracker.finish("KILLED")

    again = MlflowTracker(TrackingConfig(uri=uri, experiment_name="study"))
    again.reopen(run_id)
    assert client.get_run(run_id).info.status == "RUNNING"
    assert again.logged_generations() == {0, 1, 2}
    again.finish()
    run = client.get_run(run_id)
    assert run.info.status == "FINISHED" and len(run.data.params) == 250
    assert run.data.tags["experiment"] == "exp2"
