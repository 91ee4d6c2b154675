"""Training runs: the Hydra entry point (``python -m neatm.train``), its config schema and the loop."""

from .config import ConfigError, TrainConfig, register, to_container, to_train_config
from .loop import Stopped, TrainResult, train
from .recorders import Recorder, run_tags

__all__ = [
    "ConfigError",
    "TrainConfig",
    "Recorder",
    "Stopped",
    "TrainResult",
    "register",
    "run_tags",
    "to_container",
    "to_train_config",
    "train",
]
