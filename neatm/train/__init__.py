"""Training runs: the Hydra entry point (``python -m neatm.train``), its config schema and the loop."""

from .config import ConfigError, TrainConfig, register, to_container, to_train_config
from .loop import TrainResult, run_tags, train

__all__ = [
    "ConfigError",
    "TrainConfig",
    "TrainResult",
    "register",
    "run_tags",
    "to_container",
    "to_train_config",
    "train",
]
