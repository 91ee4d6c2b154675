"""Held-out scoring in a run, the per-generation protocol metrics, and a run of each protocol preset."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mlflow.tracking import MlflowClient

from neatm.evaluate import make_evaluator
from neatm.morph.genes import SENSOR_CODEC
from neatm.neat.serialization import load_genome
from neatm.train import Recorder, train
from neatm.train.recorders import Run

from .helpers import RUN, train_config, without_timing


def test_heldout_every_k_generations_and_at_the_end(in_tmp):
    config = train_config(*RUN, "tracking=off", "generations=5", "evaluator.heldout_every=2")
    result = train(config, in_tmp / "run")
    history = json.loads(result.checkpoint.read_text())["history"]
    assert [("heldout_fitness" in h) for h in history] == [False, True, False, True, True]
    # the last one is the final best genome on the run's 2 (scale=tiny) held-out layouts
    best = load_genome(in_tmp / "run" / "best" / "genome.json", SENSOR_CODEC)
    with make_evaluator(
        config.evaluator, config.task, config.sim, config.seed, Run(config, in_tmp).decoder
    ) as ev:
        (runs,) = ev.evaluate_heldout([best]).episodes
    scores = [e.fitness for e in runs]
    assert len(scores) == 2
    assert (history[-1]["heldout_fitness"], history[-1]["heldout_fitness_std"]) == (
        float(np.mean(scores)),
        float(np.std(scores)),
    )
    for h in history:
        assert h["best_new_child"] <= h["best_fitness"] and h["mean_distance"] >= 0


def test_a_run_of_each_protocol_is_tagged_with_it(in_tmp):
    uri = f"sqlite:///{in_tmp}/mlflow.db"
    client = MlflowClient(uri)
    for protocol in ("report", "original"):
        config = train_config(*RUN, f"protocol={protocol}", "generations=2", f"tracking.uri={uri}")
        result = train(config, in_tmp / protocol)
        run = client.get_run(result.run_id)
        assert run.data.tags["protocol"] == protocol
        assert "heldout_fitness" in run.data.metrics and "best_new_child" in run.data.metrics


class StopAfterFirst(Recorder):
    def generation(self, run, record) -> None:
        if record.generation == 0:
            raise KeyboardInterrupt


def test_protocol_original_resumes_as_if_never_stopped(in_tmp):
    # its switches live in the checkpoint's config, so the resumed run rebuilds the same operators
    run = [*RUN, "protocol=original", "generations=3", "tracking=off"]
    whole = train(train_config(*run), in_tmp / "whole")
    with pytest.raises(KeyboardInterrupt):
        train(train_config(*run), in_tmp / "first", extra_recorders=[StopAfterFirst()])
    rest = train(train_config(*RUN, "tracking=off", f"resume={in_tmp}/first"), in_tmp / "rest")
    a, b = (json.loads(r.checkpoint.read_text()) for r in (whole, rest))
    assert a["population"] == b["population"]
    assert without_timing(a["history"]) == without_timing(b["history"])
