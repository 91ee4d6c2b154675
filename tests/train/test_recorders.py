"""A run's side effects are recorders, called in order; adding one (or a metric) is one list entry."""

from __future__ import annotations

import json

import pytest

from neatm.train import Recorder, loop, train
from neatm.train.recorders import CheckpointRecorder, Console, RunFiles, recorders

from .helpers import RUN, train_config

SHORT = [*RUN, "generations=2", "tracking=off", "replay.enabled=false"]


class Spy(Recorder):
    def __init__(self) -> None:
        self.events: list[tuple] = []

    def start(self, run, state, resuming):
        self.events.append(("start", resuming))

    def new_best(self, run, population, generation):
        self.events.append(("new_best", generation))

    def generation(self, run, record):
        # The run's own recorders went first: this generation's checkpoint is on disk.
        saved = json.loads(run.checkpoint_path.read_text())["generation"]
        self.events.append(("generation", record.generation, saved))

    def finish(self, run, population, state, final):
        self.events.append(("finish", final["generations"]))

    def close(self, status):
        self.events.append(("close", status))


def test_tracking_off_puts_the_null_recorder_in_mlflows_place():
    listed = recorders(None)
    assert [type(r) for r in listed] == [RunFiles, CheckpointRecorder, Recorder, Console]


def test_every_recorder_sees_the_events_in_order(in_tmp):
    spy = Spy()
    train(train_config(*SHORT), in_tmp / "run", extra_recorders=[spy])
    generations = [e for e in spy.events if e[0] == "generation"]
    assert generations == [("generation", 0, 1), ("generation", 1, 2)]
    assert spy.events[0] == ("start", False) and spy.events[1] == ("new_best", 0)  # generation 0 is a best
    assert spy.events[-2:] == [("finish", 2.0), ("close", "FINISHED")]


def test_a_failing_run_is_closed_as_failed(in_tmp):
    class Boom(Recorder):
        def generation(self, run, record):
            raise RuntimeError("boom")

    spy = Spy()
    with pytest.raises(RuntimeError, match="boom"):
        train(train_config(*SHORT), in_tmp / "run", extra_recorders=[Boom(), spy])
    assert spy.events[-1] == ("close", "FAILED")


def test_a_metric_recorder_before_the_checkpoint_reaches_the_history(in_tmp, monkeypatch):
    class Extra(Recorder):
        def generation(self, run, record):
            record.metrics["extra"] = float(record.generation) + 0.5

    monkeypatch.setattr(loop, "recorders", lambda tracker: [Extra(), *recorders(tracker)])
    result = train(train_config(*SHORT), in_tmp / "run")
    history = json.loads(result.checkpoint.read_text())["history"]
    assert [h["extra"] for h in history] == [0.5, 1.5]
