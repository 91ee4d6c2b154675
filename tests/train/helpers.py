"""Shared helpers: compose conf/ with Hydra's compose API."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir

from neatm.train import TrainConfig, to_train_config

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"
SWEEPS = ROOT / "sweeps"

#: A run of a few seconds whose fitness is not all zero: 300 steps let robots bring in a resource.
TINY = ["scale=tiny", "evaluator=serial", "task.max_steps=300", "replay.steps=30", "replay.every=5"]
#: The run the kill-and-resume tests interrupt, and compare with the same run left alone.
RUN = ["+experiment=exp1", "method=neatm", "generations=4", *TINY]


def compose_cfg(*overrides: str, config_dir: Path = CONF, config_name: str = "config", **kwargs):
    with initialize_config_dir(version_base="1.3", config_dir=str(config_dir)):
        return compose(config_name, overrides=list(overrides), **kwargs)


def train_config(*overrides: str) -> TrainConfig:
    return to_train_config(compose_cfg(*overrides))


def without_timing(history: list[dict[str, float]]) -> list[dict[str, float]]:
    return [{k: v for k, v in h.items() if k != "eval_seconds"} for h in history]
