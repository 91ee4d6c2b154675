"""A run interrupted and resumed is the same run as one never interrupted, in its files and in MLflow."""

from __future__ import annotations

import json
from pathlib import Path
from urllib.parse import urlparse

import pytest
from mlflow.tracking import MlflowClient

from neatm.checkpoint import CheckpointError
from neatm.train import Recorder, Stopped, train

from .helpers import RUN, train_config, without_timing


class Interrupt(KeyboardInterrupt):
    """Stands for Ctrl-C after a generation is recorded."""


class StopAfter(Recorder):
    """Interrupts the run once ``generation`` is recorded by every recorder of the run."""

    def __init__(self, generation: int) -> None:
        self.stop = generation

    def generation(self, run, record) -> None:
        if record.generation == self.stop:
            raise Interrupt


def test_interrupted_and_resumed_equals_uninterrupted(in_tmp, uninterrupted):
    uri = f"sqlite:///{in_tmp}/mlflow.db"
    stop = r"stopped by Ctrl-C in generation 2/4; kept the checkpoint after generation 1 \(.*first"
    with pytest.raises(
        Stopped, match=stop + r".*resume with: python -m neatm.train resume=.*first tracking.uri"
    ):
        train(train_config(*RUN, f"tracking.uri={uri}"), in_tmp / "first", extra_recorders=[StopAfter(0)])
    first = json.loads((in_tmp / "first" / "checkpoint.json").read_text())
    assert first["generation"] == 1
    assert "config" not in first["population"] and "neat" in first["config"]  # the NEAT config once
    client = MlflowClient(uri)
    assert client.get_run(first["run_id"]).info.status == "KILLED"

    # Resume from the checkpoint folder; the run's settings come from the checkpoint.
    invocation = train_config(
        "+experiment=exp1", "evaluator=serial", f"tracking.uri={uri}", f"resume={in_tmp}/first"
    )
    resumed = train(invocation, in_tmp / "rest")
    assert resumed.run_id == first["run_id"]
    assert resumed.generations == 4 and resumed.best_fitness == uninterrupted["best_fitness"]

    state = json.loads(resumed.checkpoint.read_text())
    assert state["population"] == uninterrupted["population"]  # genomes, species, innovations, RNG
    assert without_timing(state["history"]) == without_timing(uninterrupted["history"])
    assert state["genome_stats"] == uninterrupted["genome_stats"]
    assert uninterrupted["best_fitness"] > 0  # a run with something to compare

    run = client.get_run(resumed.run_id)
    assert run.info.status == "FINISHED"
    logged = sorted(client.get_metric_history(resumed.run_id, "mean_fitness"), key=lambda m: m.step)
    assert [m.step for m in logged] == [0, 1, 2, 3]  # every generation once: none lost, none repeated
    assert [m.value for m in logged] == [h["mean_fitness"] for h in uninterrupted["history"]]


def test_stops_at_the_convergence_fitness(in_tmp):
    result = train(train_config(*RUN, "tracking=off", "stop_fitness=0"), in_tmp / "run")
    assert result.converged and result.generations == 1


def test_a_morphology_above_the_sensor_cap_is_refused_before_any_work(in_tmp):
    with pytest.raises(ValueError, match="max_sensors"):
        train(train_config(*RUN, "morphology=khepera", "morph.max_sensors=5"), in_tmp / "run")
    assert not (in_tmp / "mlflow.db").exists()


def _artifact_file(client: MlflowClient, run_id: str, path: str) -> Path:
    root = client.get_run(run_id).info.artifact_uri
    return Path(urlparse(root).path if root.startswith("file:") else root) / path


def test_a_checkpoint_copy_cut_short_is_skipped_on_resume(in_tmp, uninterrupted, capsys):
    uri = f"sqlite:///{in_tmp}/mlflow.db"
    with pytest.raises(Stopped):
        train(train_config(*RUN, f"tracking.uri={uri}"), in_tmp / "first", extra_recorders=[StopAfter(1)])
    run_id = json.loads((in_tmp / "first" / "checkpoint.json").read_text())["run_id"]
    client = MlflowClient(uri)
    # What a kill in the middle of MLflow's copy leaves: the first half of the file.
    main = _artifact_file(client, run_id, "checkpoint/checkpoint.json")
    main.write_text(main.read_text()[: main.stat().st_size // 2])

    invocation = train_config(
        "+experiment=exp1", "evaluator=serial", f"tracking.uri={uri}", f"resume={run_id}"
    )
    resumed = train(invocation, in_tmp / "rest")
    assert "resuming at generation 2" in capsys.readouterr().out  # from the whole backup copy
    state = json.loads(resumed.checkpoint.read_text())
    assert state["population"] == uninterrupted["population"]
    assert without_timing(state["history"]) == without_timing(uninterrupted["history"])

    # With no whole copy left, the resume is refused with one line naming the run.
    for path in ("checkpoint/checkpoint.json", "checkpoint/backup/checkpoint.json"):
        _artifact_file(client, run_id, path).write_text('{"format": "neatm.checkpoint", "vers')
    with pytest.raises(CheckpointError, match=f"MLflow run {run_id} has no readable checkpoint artifact"):
        train(invocation, in_tmp / "again")
    assert not (in_tmp / "again").exists()


def test_resume_auto_goes_on_in_the_runs_own_folder_and_leaves_a_finished_run_alone(
    in_tmp, uninterrupted, capsys
):
    uri = f"sqlite:///{in_tmp}/mlflow.db"
    folder = in_tmp / "job"
    with pytest.raises(Stopped):
        train(
            train_config(*RUN, f"tracking.uri={uri}", "resume=auto"), folder, extra_recorders=[StopAfter(1)]
        )
    # The same command again (a sweep restarted over its folders) goes on from generation 2.
    resumed = train(train_config(*RUN, f"tracking.uri={uri}", "resume=auto"), folder)
    assert "resuming at generation 2" in capsys.readouterr().out
    state = json.loads(resumed.checkpoint.read_text())
    assert state["population"] == uninterrupted["population"]
    assert without_timing(state["history"]) == without_timing(uninterrupted["history"])

    client = MlflowClient(uri)
    finished = client.get_run(resumed.run_id)
    before = (finished.info.end_time, (folder / "checkpoint.json").stat().st_mtime_ns)
    again = train(train_config(*RUN, f"tracking.uri={uri}", "resume=auto"), folder)
    assert "already finished" in capsys.readouterr().out
    assert (again.run_id, again.generations, again.best_fitness) == (resumed.run_id, 4, resumed.best_fitness)
    run = client.get_run(resumed.run_id)
    assert (run.info.status, run.info.end_time, (folder / "checkpoint.json").stat().st_mtime_ns) == (
        "FINISHED",
        *before,
    )
    exp = client.get_experiment(run.info.experiment_id)
    assert len(client.search_runs([exp.experiment_id])) == 1  # no second run was started

    # Without a checkpoint in its folder, resume=auto is a new run.
    fresh = train(train_config(*RUN, "tracking=off", "resume=auto"), in_tmp / "new")
    assert fresh.generations == 4 and fresh.best_fitness == uninterrupted["best_fitness"]
