"""``python tests/train/_held_cli.py N <overrides>``: ``python -m neatm.train <overrides>`` that holds once
its N-th generation is recorded, until a signal ends it.

The signal tests stop a tiny run once its checkpoint shows some generations. On a loaded machine the
run may finish every generation between the test reading the checkpoint and the signal landing; held,
it is still running when the signal comes, wherever in its generations that is.
"""

from __future__ import annotations

import runpy
import signal
import sys

import neatm.train.loop
from neatm.train import Recorder


class Hold(Recorder):
    """After every recorder of the run has recorded generation ``done`` (1-based), wait for a signal."""

    def __init__(self, done: int) -> None:
        self.done = done

    def generation(self, run, record) -> None:
        while record.generation + 1 == self.done:
            signal.pause()  # SIGTERM's handler raises KeyboardInterrupt out of it; SIGKILL ends the process


if __name__ == "__main__":
    hold, train = Hold(int(sys.argv.pop(1))), neatm.train.loop.train
    # neatm/train/__main__.py imports train from the loop as it runs (run as __main__, for Hydra's conf/)
    neatm.train.loop.train = lambda config, output_dir, **kwargs: train(
        config, output_dir, extra_recorders=[hold], **kwargs
    )
    runpy.run_module("neatm.train", run_name="__main__", alter_sys=True)
