"""``python -m neatm.train +experiment=exp2 method=neatm [scale=quick] [seed=3] [resume=...]``.

Hydra composes conf/ (typed by ``TrainConfig``); ``-m`` runs sweeps (see sweeps/ and docs/training.md).
"""

from __future__ import annotations

import shlex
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
    """A new run must name its experiment (a resume takes it from the checkpoint; ``resume=auto`` may
    start a new run)."""
    if resume in (None, "auto") and choices.get("experiment") is None:
        raise ConfigError(f"choose an experiment: +experiment=<one of {', '.join(sorted(EXPERIMENTS))}>")


def command_line(hydra_cfg) -> str:
    """The command that runs this job alone: its config (a sweep file's -cd/-cn) and its overrides, the
    swept values included, so each run of a study says how to run it again."""
    parts = ["python -m neatm.train"]
    search_path = [s for s in hydra_cfg.runtime.config_sources if s.provider == "command-line"]
    if search_path:
        folder = Path(search_path[0].path)
        try:  # the repository's own folders (sweeps/) as the README writes them
            folder = folder.relative_to(Path(__file__).resolve().parents[2])
        except ValueError:
            pass
        parts.append(f"-cd {folder}")
    if hydra_cfg.job.config_name != "config":
        parts.append(f"-cn {hydra_cfg.job.config_name}")
    parts += [shlex.quote(o) for o in hydra_cfg.overrides.task]
    return " ".join(parts)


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
        result = train(
            config,
            Path(hydra_cfg.runtime.output_dir),
            sweep=sweep,
            tags={
                "setup": hydra_cfg.runtime.choices.get("setup") or "none",
                "command": command_line(hydra_cfg),
            },
        )
    except (ConfigError, CheckpointError) as e:
        print(f"neatm.train: {e}", file=sys.stderr)
        sys.exit(2)
    except Stopped as e:  # one line, no traceback: the stop was asked for
        print(f"neatm.train: {e}", file=sys.stderr)
        sys.exit(130)
    return result.best_fitness


if __name__ == "__main__":
    main()
