"""`python -m neatm.train` as a user runs it: a real process, killed and resumed, and a multirun sweep."""

from __future__ import annotations

import copy
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient
from PIL import Image

from neatm.sim.morphology import KHEPERA
from neatm.train import ConfigError
from neatm.train.__main__ import check_choices

from .helpers import RUN, SWEEPS, compose_cfg

ARTIFACTS = {
    "config.yaml",
    "best/genome.json",
    "best/morphology.json",
    "best/individual.png",
    "fitness_curve.png",
    "checkpoint/checkpoint.json",
    "replay.gif",
}


#: How long a run may take before a test gives up on it: a guard against a hung run, never a measure (a
#: tiny run takes seconds alone, minutes on a loaded 2-core CI machine).
HUNG = 900


def _cli(*args: str, cwd: Path, hold: int | None = None, **kwargs) -> subprocess.Popen:
    """``python -m neatm.train args`` in ``cwd``; with ``hold``, one that waits for a signal once that
    many generations are recorded (tests/train/_held_cli.py), so a signal always finds it running."""
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    command = (
        ["-m", "neatm.train"] if hold is None else [str(Path(__file__).with_name("_held_cli.py")), str(hold)]
    )
    return subprocess.Popen(
        [sys.executable, *command, *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        **kwargs,
    )


def _artifacts(client: MlflowClient, run_id: str, path: str | None = None) -> set[str]:
    found = set()
    for info in client.list_artifacts(run_id, path):
        found |= _artifacts(client, run_id, info.path) if info.is_dir else {info.path}
    return found


def _generation_done(checkpoint: Path) -> int:
    try:
        return json.loads(checkpoint.read_text())["generation"]
    except (FileNotFoundError, json.JSONDecodeError):
        return 0


def _wait_for_generations(process: subprocess.Popen, checkpoint: Path, n: int) -> None:
    """Until the run's checkpoint records ``n`` generations done (the run still going)."""
    deadline = time.monotonic() + HUNG
    while _generation_done(checkpoint) < n:
        assert process.poll() is None, process.communicate()[0]
        assert time.monotonic() < deadline, "the run made no progress"
        time.sleep(0.05)


def test_killed_run_resumes_from_its_mlflow_run_id(tmp_path, uninterrupted):
    first = _cli(*RUN, "hydra.run.dir=first", cwd=tmp_path, hold=3)  # of 4: it cannot finish before the kill
    checkpoint = tmp_path / "first" / "checkpoint.json"
    _wait_for_generations(first, checkpoint, 2)
    first.send_signal(signal.SIGKILL)
    first.communicate()
    assert first.returncode == -signal.SIGKILL
    killed = json.loads(checkpoint.read_text())
    assert 2 <= killed["generation"] < 4

    # The default store is ./mlflow.db beside the run; resume needs only the run id.
    second = _cli(f"resume={killed['run_id']}", "evaluator=serial", "hydra.run.dir=second", cwd=tmp_path)
    out = second.communicate(timeout=HUNG)[0]
    assert second.returncode == 0, out
    # The run id's checkpoint is MLflow's copy: the kill may have come between writing the local file
    # and copying it, so the resume may redo the last generation (whose metrics were not logged yet).
    resumed_at = int(re.search(r"resuming at generation (\d+)", out).group(1))
    assert resumed_at in (killed["generation"] - 1, killed["generation"])

    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    run = client.get_run(killed["run_id"])
    assert run.info.status == "FINISHED"
    assert {k: run.data.tags[k] for k in ("experiment", "method", "seed", "morphology", "scale")} == {
        "experiment": "exp1",
        "method": "neatm",
        "seed": "0",
        "morphology": "minimal",
        "scale": "tiny",
    }
    assert run.data.params["neat.population_size"] == "6"
    for key in ("best_fitness", "mean_fitness", "coop_share", "species_count", "mean_sensors"):
        steps = sorted(m.step for m in client.get_metric_history(run.info.run_id, key))
        assert steps == [0, 1, 2, 3], key  # every generation exactly once across the kill
    assert run.data.metrics["generations"] == 4
    assert ARTIFACTS <= _artifacts(client, run.info.run_id)
    with Image.open(tmp_path / "second" / "replay.gif") as gif:
        assert gif.n_frames == 1 + 30 // 5  # the start, then every 5th of 30 steps

    # The same result as a run never interrupted.
    best = sorted(client.get_metric_history(run.info.run_id, "best_fitness"), key=lambda m: m.step)
    assert [m.value for m in best] == [h["best_fitness"] for h in uninterrupted["history"]]
    resumed = json.loads((tmp_path / "second" / "checkpoint.json").read_text())
    assert resumed["population"] == uninterrupted["population"]
    assert run.data.metrics["final_best_fitness"] == uninterrupted["best_fitness"]


def test_multirun_grid_makes_grouped_runs(tmp_path):
    sweep = _cli(
        "-m",
        "-cd",
        str(SWEEPS),
        "-cn",
        "report_grid",
        "+experiment=exp1,exp2",
        "method=neat,neatm",
        "seed=3",
        "scale=tiny",
        "evaluator=serial",
        "generations=2",
        "task.max_steps=20",
        "tracking.sweep=grid-test",
        cwd=tmp_path,
    )
    out = sweep.communicate(timeout=300)[0]
    assert sweep.returncode == 0, out
    client = MlflowClient(f"sqlite:///{tmp_path}/mlflow.db")
    experiment = client.get_experiment_by_name("neatm")
    runs = client.search_runs([experiment.experiment_id], "tags.sweep = 'grid-test'")
    assert sorted((r.data.tags["experiment"], r.data.tags["method"]) for r in runs) == [
        ("exp1", "neat"),
        ("exp1", "neatm"),
        ("exp2", "neat"),
        ("exp2", "neatm"),
    ]
    assert all(r.info.status == "FINISHED" and r.data.tags["seed"] == "3" for r in runs)
    assert all(
        r.data.tags["morphology"] == ("khepera" if r.data.tags["method"] == "neat" else "minimal")
        for r in runs
    )
    assert all(len(client.get_metric_history(r.info.run_id, "best_fitness")) == 2 for r in runs)


def test_bad_value_is_refused_before_any_work(tmp_path):
    bad = _cli("+experiment=exp2", "neat.population_size=-1", cwd=tmp_path)
    out = bad.communicate(timeout=120)[0]
    assert bad.returncode == 2
    assert "NEATConfig.population_size must be >= 2, got -1" in out
    assert not (tmp_path / "mlflow.db").exists()


def test_a_new_run_must_name_its_experiment():
    cfg = compose_cfg("method=neatm", return_hydra_config=True)
    with pytest.raises(ConfigError, match=r"choose an experiment: \+experiment="):
        check_choices(cfg.hydra.runtime.choices, cfg.resume)
    check_choices(cfg.hydra.runtime.choices, "some/checkpoint.json")  # a resume knows its experiment


def test_sigterm_stops_the_run_and_marks_it_killed(tmp_path):
    run = _cli(*RUN, "hydra.run.dir=term", cwd=tmp_path, hold=3)  # of 4: it cannot finish before the signal
    checkpoint = tmp_path / "term" / "checkpoint.json"
    _wait_for_generations(run, checkpoint, 1)
    run.send_signal(signal.SIGTERM)
    out, _ = run.communicate(timeout=HUNG)
    assert run.returncode != 0
    # one line says where it stopped, what was kept and how to go on; no traceback, no warning
    assert "Traceback" not in out and "leaked" not in out
    last = out.strip().splitlines()[-1]
    assert re.match(
        r"neatm.train: stopped by SIGTERM in generation \d/4; kept the checkpoint after generation \d ", last
    )
    assert last.endswith(f"resume with: python -m neatm.train resume={(tmp_path / 'term').resolve()}")
    run_id = json.loads(checkpoint.read_text())["run_id"]
    # A scheduler's SIGTERM must not leave the run RUNNING for ever in the store.
    assert MlflowClient(f"sqlite:///{tmp_path}/mlflow.db").get_run(run_id).info.status == "KILLED"


def _bad_files(tmp_path: Path, checkpoint: dict) -> dict[str, tuple[list[str], str]]:
    """Every kind of file a run reads, broken: the command line that reads it and the line it must print."""
    morphology = json.dumps(KHEPERA.to_dict())
    (tmp_path / "cut.json").write_text(morphology[: len(morphology) // 2])
    (tmp_path / "cut-checkpoint.json").write_text(json.dumps(checkpoint)[:1000])
    broken = copy.deepcopy(checkpoint)
    broken["population"]["genomes"][0]["links"][0][2] = 10**6  # a link to a node the genome lacks
    (tmp_path / "bad-genome").mkdir()
    (tmp_path / "bad-genome" / "checkpoint.json").write_text(json.dumps(broken))
    genome = json.dumps({"format": "neatm.genome", "version": 1, "genome": checkpoint["population"]})
    (tmp_path / "genome.json").write_text(genome[:-20])
    return {
        "morphology": (
            ["neatm.train", "+experiment=exp1", "morphology=file", "morphology.name=cut.json"],
            "neatm.train: morphology.name=cut.json: cut.json: not valid JSON, the file may be truncated",
        ),
        "checkpoint": (
            ["neatm.train", "resume=cut-checkpoint.json"],
            "neatm.train: cut-checkpoint.json: not valid JSON, the file may be truncated",
        ),
        "genome in a checkpoint": (
            ["neatm.train", "resume=bad-genome"],
            "neatm.train: resume=bad-genome: its population: genome ",
        ),
        "genome to replay": (
            ["neatm.replay", "--genome", "genome.json"],
            "python -m neatm.replay: error: genome.json: not valid JSON, the file may be truncated",
        ),
        "run id without a store": (
            ["neatm.train", f"resume={'0' * 32}"],
            f"neatm.train: resume={'0' * 32}: no MLflow store at sqlite:///mlflow.db",
        ),
    }


@pytest.mark.parametrize(
    "kind",
    ["morphology", "checkpoint", "genome in a checkpoint", "genome to replay", "run id without a store"],
)
def test_a_bad_file_is_refused_with_one_line_before_anything_is_made(tmp_path, uninterrupted, kind):
    args, line = _bad_files(tmp_path, uninterrupted)[kind]
    before = set(tmp_path.iterdir())
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    done = subprocess.run(
        [sys.executable, "-m", *args, "hydra.run.dir=out"][: None if args[0] == "neatm.train" else -1],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2, done.stdout + done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith(line), done.stderr
    # No store, no run folder beyond Hydra's own job log, no checkpoint.
    made = set(tmp_path.iterdir()) - before
    assert made <= {tmp_path / "out"}, made
    assert not (tmp_path / "out").exists() or {p.name for p in (tmp_path / "out").iterdir()} <= {
        ".hydra",
        "train.log",
    }
