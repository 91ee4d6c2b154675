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


def read_json(path: str | Path, error: type[Exception]) -> Any:
    """The parsed content of a JSON file; ``error`` with a clear message if missing, truncated or binary."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise error(f"{path} does not exist") from None
    except json.JSONDecodeError as e:
        raise error(f"{path}: not valid JSON, the file may be truncated ({e})") from None
    except UnicodeDecodeError:
        raise error(f"{path}: not valid JSON (binary content)") from None


def check_header(data: Any, fmt: str, version: int, source: str, error: type[Exception]) -> dict[str, Any]:
    """``data`` itself if it is a JSON object of format ``fmt`` (e.g. "neatm.checkpoint") and ``version``."""
    kind = fmt.removeprefix("neatm.")
    if not isinstance(data, dict):
        raise error(f"{source}: not a neatm {kind} file (a JSON {type(data).__name__}, not an object)")
    if data.get("format") != fmt:
        raise error(f"{source}: not a neatm {kind} file (format {data.get('format')!r})")
    if data.get("version") != version:
        raise error(
            f"{source}: unsupported {kind} version {data.get('version')!r} (this neatm reads {version})"
        )
    return data


def read_versioned(path: str | Path, fmt: str, version: int, error: type[Exception]) -> dict[str, Any]:
    """Read a neatm file and check its format and version (see ``check_header``)."""
    return check_header(read_json(path, error), fmt, version, str(path), error)
