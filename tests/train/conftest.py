from __future__ import annotations

import json
from pathlib import Path

import pytest

from neatm.train import train

from .helpers import RUN, train_config


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Work in tmp_path: the default sqlite store and ./mlruns land there, not in the checkout."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    return tmp_path


@pytest.fixture(scope="session")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The final checkpoint of ``RUN`` never interrupted (no tracking), shared by the resume tests."""
    result = train(train_config(*RUN, "tracking=off"), tmp_path_factory.mktemp("uninterrupted"))
    return json.loads(result.checkpoint.read_text())
