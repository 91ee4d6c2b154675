"""A Hydra callback for the launcher tests: every job of a sweep waits at its start until all have started.

It proves that a launcher ran the jobs at once without reading clocks: a job that saw all the others
start leaves a ``together-N`` mark; a launcher that ran them one after another leaves the first job
waiting for a job that never starts, and no mark. (Hydra turns a callback's exception into a warning and
goes on, so the marks, not the exception, are what a test reads.) Past it, the jobs train and write the
one sqlite store side by side.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class StartTogether(Callback):
    """``hydra.callbacks.together={_target_: tests.cluster.start_together.StartTogether, dir: D, jobs: N}``"""

    def __init__(self, dir: str, jobs: int, patience_s: float = 300.0) -> None:
        self.dir = Path(dir)
        self.jobs = jobs
        self.patience_s = patience_s

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        job = HydraConfig.get().job.num
        (self.dir / f"job-{job}").touch()
        deadline = time.monotonic() + self.patience_s
        while len(list(self.dir.glob("job-*"))) < self.jobs:
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"start_together: only {len(list(self.dir.glob('job-*')))} of {self.jobs} jobs started "
                    f"within {self.patience_s:.0f} s: the launcher did not run them at once"
                )
            time.sleep(0.05)
        (self.dir / f"together-{job}").touch()
