"""Running ``python -m neatm.train`` as a cluster user does, and reading what it left in the store."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from mlflow.entities import Run
from mlflow.tracking import MlflowClient

ROOT = Path(__file__).resolve().parents[2]
SWEEPS = ROOT / "sweeps"
#: The tiniest run that exercises every path: 3 generations of 6 genomes, 300-step episodes (robots
#: bring in resources, so fitness is not all zero), a 30-step replay.
TINY = ["scale=tiny", "task.max_steps=300", "replay.steps=30", "replay.every=10"]
#: A 2-job sweep: one method, two seeds.
SWEEP = ["-m", "-cd", str(SWEEPS), "-cn", "report_grid", "+experiment=exp1", "method=neat", "seed=0,1"]


def environment(**extra: str) -> dict[str, str]:
    """This checkout first on the path (the jobs, and Ray's workers, import this neatm), no inherited
    tracking URI."""
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p)
    return {**env, **extra}


def neatm_train(*args: str, cwd: Path, env: dict[str, str] | None = None) -> str:
    """Run the trainer to the end; its output (stdout and stderr), asserting it succeeded."""
    done = subprocess.run(
        [sys.executable, "-m", "neatm.train", *args],
        cwd=cwd,
        env=env or environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout
    return done.stdout


def sweep_runs(store: Path, sweep: str) -> list[Run]:
    client = MlflowClient(f"sqlite:///{store}")
    experiment = client.get_experiment_by_name("neatm")
    return client.search_runs([experiment.experiment_id], f"tags.sweep = '{sweep}'")


def assert_every_run_whole(store: Path, sweep: str, generations: int = 3) -> list[Run]:
    """Both seeds' runs finished, each generation's metrics there exactly once, the checkpoint copied."""
    client = MlflowClient(f"sqlite:///{store}")
    runs = sweep_runs(store, sweep)
    assert sorted(r.data.tags["seed"] for r in runs) == ["0", "1"]
    for run in runs:
        assert run.info.status == "FINISHED"
        for key in ("best_fitness", "mean_fitness", "species_count"):
            steps = sorted(m.step for m in client.get_metric_history(run.info.run_id, key))
            assert steps == list(range(generations)), (key, steps)
        assert run.data.metrics["generations"] == generations
        names = {a.path for a in client.list_artifacts(run.info.run_id, "checkpoint")}
        assert "checkpoint/checkpoint.json" in names
    return runs


def start_together(tmp_path: Path, jobs: int = 2) -> list[str]:
    """Overrides that make every job wait at its start for the others (tests/cluster/start_together.py);
    ``assert_started_together`` then reads whether they all did, with no clock read."""
    node = "+hydra.callbacks.together"
    return [
        f"{node}._target_=tests.cluster.start_together.StartTogether",
        f"{node}.dir={tmp_path / 'started'}",
        f"{node}.jobs={jobs}",
    ]


def assert_started_together(tmp_path: Path, jobs: int = 2) -> None:
    """Every job saw all the others start before it went on: the launcher ran them at once."""
    marks = sorted(p.name for p in (tmp_path / "started").glob("together-*"))
    assert marks == [f"together-{job}" for job in range(jobs)], marks
