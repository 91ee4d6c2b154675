"""The MLflow side: the store made once before a sweep, params in batches, generations as steps, and a
run as the UI shows it (experiment view, tags, description, code version, key metrics, the URL)."""

from __future__ import annotations

import json
import re

from mlflow.tracking import MlflowClient
from omegaconf import OmegaConf

import neatm
from neatm.track import (
    MlflowTracker,
    PrepareStore,
    TrackingConfig,
    flatten,
    mlflow_tracker,
    tracking_uri,
    ui_hint,
)
from neatm.track.mlflow_tracker import code_version, describe
from neatm.track.store import VIEW_KEY
from neatm.train import run_tags, train

from .helpers import RUN, train_config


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
    again.reopen(run_id, 3)
    assert client.get_run(run_id).info.status == "RUNNING"
    assert again.logged_generations() == {0, 1, 2}
    again.finish()
    run = client.get_run(run_id)
    assert run.info.status == "FINISHED" and len(run.data.params) == 250
    assert run.data.tags["experiment"] == "exp2"


def test_a_resume_with_other_code_is_recorded_on_the_run(in_tmp, monkeypatch):
    uri = f"sqlite:///{in_tmp}/store.db"
    client = MlflowClient(uri)
    first = {"git_commit": "a" * 40, "git_dirty": "false"}
    monkeypatch.setattr(mlflow_tracker, "code_version", lambda: first)
    run_id = MlflowTracker(TrackingConfig(uri=uri)).start({"experiment": "exp2"}, {}, run_name="r")
    note = client.get_run(run_id).data.tags["mlflow.note.content"]

    def resume(version: dict[str, str], generation: int) -> dict[str, str]:
        monkeypatch.setattr(mlflow_tracker, "code_version", lambda: version)
        MlflowTracker(TrackingConfig(uri=uri)).reopen(run_id, generation)
        return client.get_run(run_id).data.tags

    assert "resumed_code" not in resume(first, 4)  # the same code: nothing to say
    tags = resume({"git_commit": "b" * 40, "git_dirty": "true"}, 7)
    assert tags["resumed_code"] == "generation 7: bbbbbbbbbbbb (with uncommitted changes)"
    assert tags["mlflow.note.content"] == (
        f"{note} Resumed at generation 7 with code bbbbbbbbbbbb (with uncommitted changes)."
    )
    assert tags["git_commit"] == "a" * 40  # the version the run started with
    resume({"git_commit": "b" * 40, "git_dirty": "true"}, 9)  # the version that wrote it last: no entry
    tags = resume(first, 12)  # back to the first version: a switch, said
    assert tags["resumed_code"] == (
        "generation 7: bbbbbbbbbbbb (with uncommitted changes); generation 12: aaaaaaaaaaaa"
    )


def test_a_run_reads_back_as_a_researcher_sees_it(in_tmp, capsys):
    uri = f"sqlite:///{in_tmp}/store.db"
    result = train(train_config(*RUN, "generations=2", f"tracking.uri={uri}"), in_tmp / "r", sweep="s1")
    client = MlflowClient(uri)
    run = client.get_run(result.run_id)
    experiment = client.get_experiment(run.info.experiment_id)

    # The experiment opens as training runs, with the key columns, best run first.
    assert experiment.tags["mlflow.experimentKind"] == "custom_model_development"
    view = json.loads(experiment.tags[f"mlflow.sharedViewState.{VIEW_KEY}"])
    assert {"metrics.`best_fitness`", "metrics.`generations`", "metrics.`converged`"} <= set(
        view["selectedColumns"]
    )
    assert view["orderByKey"] == "metrics.`best_so_far`" and view["orderByAsc"] is False

    tags = run.data.tags
    assert (tags["world"], tags["protocol"]) == ("report", "report")  # no such group in this config
    assert re.fullmatch(r"[0-9a-f]{40}", tags["git_commit"]) and tags["git_dirty"] in ("true", "false")
    assert tags["mlflow.source.git.commit"] == tags["git_commit"]  # the UI's Version column
    assert tags["mlflow.note.content"].startswith(
        "**exp1 x neatm**, morphology `minimal`, world `report`, protocol `report`, seed 0; scale `tiny`, "
        "sweep `s1`. Code "
    )
    metrics = run.data.metrics
    assert metrics["best_so_far"] == metrics["final_best_fitness"] == result.best_fitness
    assert (metrics["generations"], metrics["converged"]) == (2, 0)
    assert "best_fitness" in metrics

    # The start and end lines say where to look.
    out = capsys.readouterr().out
    exp_id = experiment.experiment_id
    page = (
        f"http://127.0.0.1:5000/#/experiments/{exp_id}/runs?workflowType=machine_learning"
        f"&viewStateShareKey={VIEW_KEY}"
    )
    start, end = (line for line in out.splitlines() if line.startswith("neatm.train:"))
    assert f"browse with `python -m neatm.ui --store {uri}`, then {page}" in start
    assert page in end and f"/#/experiments/{exp_id}/runs/{result.run_id}?workflowType=" in end


def test_the_url_of_a_tracking_server_is_its_own():
    assert ui_hint("http://mlflow-host:5000/", "7") == (
        "open http://mlflow-host:5000/#/experiments/7/runs?workflowType=machine_learning"
        f"&viewStateShareKey={VIEW_KEY}"
    )


def test_code_version_outside_a_checkout(tmp_path, monkeypatch):
    package = tmp_path / "site-packages" / "neatm"
    package.mkdir(parents=True)
    monkeypatch.setattr(neatm, "__file__", str(package / "__init__.py"))
    assert code_version() == {"git_commit": "unknown", "git_dirty": "unknown"}
    assert "Code unknown." in describe({"git_commit": "unknown", "git_dirty": "unknown"})


def test_the_presets_a_run_was_composed_from_are_tags():
    tags = run_tags(train_config(*RUN, "world=original"), "s")
    assert (tags["world"], tags["protocol"], tags["sweep"]) == ("original", "report", "s")
