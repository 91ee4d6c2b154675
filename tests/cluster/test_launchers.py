"""Sweeps through Hydra's parallel launchers, for real on this machine, into one sqlite store.

Two jobs at once write the same sqlite file: every run and every generation must arrive, and no job may
fail with "database is locked" (MLflow waits on the lock, see neatm/track/store.py).
"""

from __future__ import annotations

import pytest

from .cluster_helpers import SWEEP, TINY, assert_every_run_whole, neatm_train, overlap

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
        cwd=tmp_path,
    )
    assert "Joblib.Parallel(n_jobs=2" in out
    assert "database is locked" not in out
    assert overlap(assert_every_run_whole(tmp_path / "mlflow.db", "joblib"))


def test_submitit_local_runs_the_same_sweep(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    out = neatm_train(
        *SWEEP,
        *TINY,
        "evaluator=serial",
        "tracking.sweep=submitit",
        "hydra/launcher=submitit_local",
        "hydra.launcher.timeout_min=10",
        cwd=tmp_path,
    )
    assert "Submitit 'local' sweep output dir" in out
    # Each job's own output is in its submitit log, beside the job's folder.
    logs = "".join(p.read_text() for p in tmp_path.glob("multirun/**/.submitit/*/*_log.*"))
    assert logs.count("neatm.train: done after 3 generations") == 2
    assert "database is locked" not in logs and "Traceback" not in logs
    assert overlap(assert_every_run_whole(tmp_path / "mlflow.db", "submitit"))
