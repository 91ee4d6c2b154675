"""Atomic JSON files: every file neatm writes (genomes, populations, morphologies, checkpoints)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any


def write_json(path: str | Path, data: Any, indent: int | None = None) -> None:
    """Write ``data`` to ``path`` atomically: a temp file in the same folder, fsync, then os.replace.

    A reader (a resume, an MLflow upload, another process) never sees a half-written file, and a crash
    leaves the previous version in place.
    """
    path = Path(path)
    text = json.dumps(data, allow_nan=False, indent=indent) + "\n"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide a run's files from the other users of a store
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
