"""``python -m neatm.ui`` starts the MLflow UI without its job runner unless asked."""

from __future__ import annotations

import pytest

from neatm import ui


class _Client:
    def __init__(self, uri: str) -> None:
        pass

    def get_experiment_by_name(self, name):
        return None  # a store without the study's experiment yet


@pytest.mark.parametrize(
    ("argv", "environment", "expected"),
    [([], {}, "false"), (["--jobs"], {}, "true"), ([], {ui.JOB_EXECUTION: "true"}, "true")],
)
def test_the_server_runs_without_job_execution_unless_asked(monkeypatch, capsys, argv, environment, expected):
    started = {}
    monkeypatch.setattr(ui, "store_exists", lambda uri: True)
    monkeypatch.setattr(ui, "MlflowClient", _Client)
    monkeypatch.setattr(ui.os, "environ", {"HOME": "/home/x", **environment})
    monkeypatch.setattr(ui.os, "execve", lambda path, args, env: started.update(args=args, env=env))
    ui.main(["--store", "sqlite:///x.db", *argv])
    assert started["env"][ui.JOB_EXECUTION] == expected and started["env"]["HOME"] == "/home/x"
    assert started["args"][1:4] == ["-m", "mlflow", "ui"]
    assert "open http://127.0.0.1:5000" in capsys.readouterr().out
