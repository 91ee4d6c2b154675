"""A run interrupted and resumed is the same run as one never interrupted, in its files and in MLflow."""

from __future__ import annotations

import json

import pytest
from mlflow.tracking import MlflowClient

from neatm.train import train

from .helpers import TINY, train_config

RUN = ["+experiment=exp1", "method=neatm", "generations=3", *TINY]


class Interrupt(KeyboardInterrupt):
    """Stands for Ctrl-C after a generation is recorded."""


def _stop_after(generation: int):
    def hook(g: int) -> None:
        if g == generation:
            raise Interrupt

    return hook


def _without_timing(history):
    return [{k: v for k, v in h.items() if k != "eval_seconds"} for h in history]


def test_interrupted_and_resumed_equals_uninterrupted(in_tmp):
    uri = f"sqlite:///{in_tmp}/mlflow.db"
    whole = train(train_config(*RUN, f"tracking.uri={uri}"), in_tmp / "whole")

    with pytest.raises(Interrupt):
        train(train_config(*RUN, f"tracking.uri={uri}"), in_tmp / "first", on_generation=_stop_after(0))
    first = json.loads((in_tmp / "first" / "checkpoint.json").read_text())
    assert first["generation"] == 1
    client = MlflowClient(uri)
    assert client.get_run(first["run_id"]).info.status == "KILLED"

    # Resume from the checkpoint file; the experiment settings come from the checkpoint.
    resumed = train(
        train_config("+experiment=exp1", "evaluator=serial", f"tracking.uri={uri}", f"resume={in_tmp}/first"),
        in_tmp / "rest",
    )
    assert resumed.run_id == first["run_id"] != whole.run_id
    assert (resumed.generations, resumed.best_fitness) == (whole.generations, whole.best_fitness)

    a = json.loads(whole.checkpoint.read_text())
    b = json.loads(resumed.checkpoint.read_text())
    assert b["population"] == a["population"]  # genomes, species, innovations, RNG state: identical
    assert _without_timing(b["history"]) == _without_timing(a["history"])
    assert b["genome_stats"] == a["genome_stats"]
    assert a["history"][-1]["best_so_far"] > 0  # a run with something to compare

    for run_id in (whole.run_id, resumed.run_id):
        run = client.get_run(run_id)
        assert run.info.status == "FINISHED"
        steps = [m.step for m in client.get_metric_history(run_id, "best_fitness")]
        assert sorted(steps) == [0, 1, 2]  # every generation once: none lost, none repeated

    def curve(run_id: str) -> list[float]:
        return [
            m.value for m in sorted(client.get_metric_history(run_id, "mean_fitness"), key=lambda m: m.step)
        ]

    assert curve(resumed.run_id) == curve(whole.run_id)


def test_stops_at_the_convergence_fitness(in_tmp):
    result = train(train_config(*RUN, "tracking=off", "stop_fitness=0"), in_tmp / "run")
    assert result.converged and result.generations == 1


def test_a_morphology_above_the_sensor_cap_is_refused_before_any_work(in_tmp):
    with pytest.raises(ValueError, match="max_sensors"):
        train(train_config(*RUN, "morphology=khepera", "morph.max_sensors=5"), in_tmp / "run")
    assert not (in_tmp / "mlflow.db").exists()
