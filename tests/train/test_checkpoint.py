"""Checkpoints: versioned JSON, atomic writes, clear errors on a truncated or foreign file."""

from __future__ import annotations

import json
import math
from pathlib import Path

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


#: Written by `python -m neatm.train +experiment=exp1 scale=tiny tracking=off setup=original
#: evaluator=serial` at 8565512, before SimConfig had parts: its config's ``sim`` is flat.
OLD = Path(__file__).with_name("data") / "checkpoint_8565512_original.json"


def test_a_checkpoint_of_the_flat_sim_shape_loads_and_resumes(tmp_path):
    from neatm.sim.presets import world_config
    from neatm.train import train
    from neatm.train.loop import load_resume_checkpoint, resumed_config

    from .helpers import train_config

    old = json.loads(OLD.read_text())
    assert "physics_hz" in old["config"]["sim"] and old["generation"] == 3
    checkpoint = load_resume_checkpoint(str(OLD), None)
    config = resumed_config(checkpoint, train_config("+experiment=exp1", "tracking=off", "evaluator=serial"))
    # the flat fields land in their parts, the renamed ones under their new names: world=original as it was
    # at 8565512, before issue 19 measured the pickup skin (0.02 -> 0.005) and added weld_bounce and
    # sensors.jbox2d_rotation (off then)
    as_it_was = world_config(
        "original", pickup={"pickup_skin": 0.02, "weld_bounce": False}, sensors={"jbox2d_rotation": False}
    )
    assert config.sim == as_it_was
    assert (config.sim.drive.model, config.sim.placement.rule, config.sim.physics.physics_hz) == (
        "force",
        "boxes",
        10.0,
    )
    # and a run stopped there goes on from it (one more generation), its checkpoint now of the parts' shape
    old["config"]["generations"] = 4
    (tmp_path / "checkpoint.json").write_text(json.dumps(old))
    invocation = train_config("+experiment=exp1", "tracking=off", "evaluator=serial", f"resume={tmp_path}")
    result = train(invocation, tmp_path / "rest")
    resumed = json.loads(result.checkpoint.read_text())
    assert resumed["generation"] == 4 and resumed["config"]["sim"]["physics"]["physics_hz"] == 10.0
