"""Sweeps through Hydra's parallel launchers, for real on this machine, into one sqlite store.

Two jobs at once write the same sqlite file: every run and every generation must arrive, and no job may
fail with "database is locked" (MLflow waits on the lock, see neatm/track/store.py). "At once" is made
sure of, not timed: each job waits at its start until both have started (start_together), so a launcher
that ran them one after another leaves the first job waiting in vain, and the test fails.
"""

from __future__ import annotations

import pytest

from .cluster_helpers import (
    SWEEP,
    TINY,
    assert_every_run_whole,
    assert_started_together,
    neatm_train,
    start_together,
)

pytestmark = pytest.mark.slow


def test_joblib_runs_two_jobs_at_once_on_one_store(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_joblib_launcher")
    out = neatm_train(
        *SWEEP,
        *TINY,
        "evaluator=serial",
        "tracking.sweep=joblib",
        "hydra/launcher=joblib",
        "hydra.launcher.n_jobs=2",
        *start_together(tmp_path),
        cwd=tmp_path,
    )
    assert "Joblib.Parallel(n_jobs=2" in out
    assert "database is locked" not in out
    assert_started_together(tmp_path)
    assert_every_run_whole(tmp_path / "mlflow.db", "joblib")


def test_submitit_local_runs_the_same_sweep(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    out = neatm_train(
        *SWEEP,
        *TINY,
        "evaluator=serial",
        "tracking.sweep=submitit",
        "hydra/launcher=submitit_local",
        "hydra.launcher.timeout_min=10",
        *start_together(tmp_path),
        cwd=tmp_path,
    )
    assert "Submitit 'local' sweep output dir" in out
    # Each job's own output is in its submitit log, beside the job's folder.
    logs = "".join(p.read_text() for p in tmp_path.glob("multirun/**/.submitit/*/*_log.*"))
    assert logs.count("neatm.train: done after 3 generations") == 2
    assert "database is locked" not in logs and "Traceback" not in logs
    assert_started_together(tmp_path)
    assert_every_run_whole(tmp_path / "mlflow.db", "submitit")
