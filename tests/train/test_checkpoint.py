"""Checkpoints: versioned JSON, atomic writes, clear errors on a truncated or foreign file."""

from __future__ import annotations

import json
import math

import pytest

from neatm.checkpoint import FILENAME, Checkpoint, CheckpointError


def _checkpoint() -> Checkpoint:
    return Checkpoint(
        generation=2,
        config={"method": "neatm"},
        population={"format": "neatm.population"},
        history=[{"best_fitness": 1.0}, {"best_fitness": 2.5}],
        genome_stats={"7": {"value_collected": 1.0, "steps": 300.0, "coop_share": 0.5}},
        best_fitness=2.5,
        best_generation=1,
        run_id="0" * 32,
    )


def test_round_trip(tmp_path):
    ckpt = _checkpoint()
    ckpt.save(tmp_path / FILENAME)
    assert Checkpoint.load(tmp_path / FILENAME) == ckpt
    assert Checkpoint.load(tmp_path) == ckpt  # a folder means its checkpoint.json


def test_fresh_checkpoint_has_no_best():
    ckpt = Checkpoint(0, {}, {})
    assert ckpt.best_fitness == -math.inf and ckpt.history == []


def test_write_is_atomic_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / FILENAME
    _checkpoint().save(path)
    broken = _checkpoint()
    broken.config = {"not json": object()}
    with pytest.raises(TypeError):
        broken.save(path)
    assert Checkpoint.load(path) == _checkpoint()  # the failed write did not touch the old file
    assert [p.name for p in tmp_path.iterdir()] == [FILENAME]


def test_truncated_file(tmp_path):
    path = tmp_path / FILENAME
    _checkpoint().save(path)
    path.write_text(path.read_text()[:40])
    with pytest.raises(CheckpointError, match="truncated"):
        Checkpoint.load(path)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"format": "neatm.population"}, "not a neatm checkpoint"),
        ({"version": 99}, "unsupported checkpoint version"),
        ({"generation": "2"}, "'generation' has the wrong type"),
        ({"generation": 3}, "metrics for 2 generations but 3"),
        ({"converged": 1}, "'converged' has the wrong type"),
    ],
)
def test_bad_content(tmp_path, change, message):
    data = _checkpoint().to_dict() | change
    (tmp_path / FILENAME).write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match=message):
        Checkpoint.load(tmp_path / FILENAME)


def test_missing_key_and_missing_file(tmp_path):
    data = _checkpoint().to_dict()
    del data["history"]
    (tmp_path / FILENAME).write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match="missing 'history'"):
        Checkpoint.load(tmp_path / FILENAME)
    with pytest.raises(CheckpointError, match="does not exist"):
        Checkpoint.load(tmp_path / "nowhere.json")
