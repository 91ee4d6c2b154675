"""Functions that test workers run (a module of its own so that spawned workers can import them)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def square(x: int) -> int:
    return x * x


def fail(x: int) -> int:
    raise ValueError(f"bad unit {x}")


def die_once(arg: tuple[str, int]) -> int:
    """Kill this worker the first time any worker sees unit ``arg`` (marked by a file), then square."""
    marker, x = Path(arg[0]), arg[1]
    try:  # O_EXCL: exactly one worker creates the marker, even when two start at the same moment
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
        os.kill(os.getpid(), signal.SIGKILL)
    except FileExistsError:
        pass
    return x * x


def always_die(x: int) -> int:
    os._exit(3)


def sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds
