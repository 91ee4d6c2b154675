"""``python -m neatm.train +experiment=exp2 method=neatm [scale=quick] [seed=3] [resume=...]``.

Hydra composes conf/ (typed by ``TrainConfig``); ``-m`` runs sweeps (see sweeps/ and docs/training.md).
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from neatm.checkpoint import CheckpointError
from neatm.sim.config import EXPERIMENTS

from .config import ConfigError, to_train_config
from .loop import Stopped, train


def _terminate(signum, frame) -> None:
    # A scheduler's SIGTERM (SLURM cancel or preemption, `kill`) stops the run like Ctrl-C: the workers
    # are stopped and the MLflow run is marked KILLED instead of staying RUNNING; resume goes on from it.
    raise KeyboardInterrupt(signal.Signals(signum).name)


def check_choices(choices: dict, resume: str | None) -> None:
    """A new run must name its experiment (a resume takes it from the checkpoint)."""
    if resume is None and choices.get("experiment") is None:
        raise ConfigError(f"choose an experiment: +experiment=<one of {', '.join(sorted(EXPERIMENTS))}>")


@hydra.main(version_base="1.3", config_path="../../conf", config_name="config")
def main(cfg: DictConfig) -> float:
    hydra_cfg = HydraConfig.get()
    signal.signal(signal.SIGTERM, _terminate)
    try:
        check_choices(hydra_cfg.runtime.choices, cfg.get("resume"))
        config = to_train_config(cfg)
        sweep = config.tracking.sweep
        if sweep is None and hydra_cfg.mode == RunMode.MULTIRUN:
            sweep = str(hydra_cfg.sweep.dir)
        result = train(config, Path(hydra_cfg.runtime.output_dir), sweep=sweep)
    except (ConfigError, CheckpointError) as e:
        print(f"neatm.train: {e}", file=sys.stderr)
        sys.exit(2)
    except Stopped as e:  # one line, no traceback: the stop was asked for
        print(f"neatm.train: {e}", file=sys.stderr)
        sys.exit(130)
    return result.best_fitness


if __name__ == "__main__":
    main()
