"""Range checks for the config dataclasses: one rule and one message shape for every part.

Each part's ``__post_init__`` calls ``check_number`` for its fields, so that a bad value (from Python or
from Hydra, after ``OmegaConf.to_object``) fails before any work with a message naming the field.
"""

from __future__ import annotations

import math
from typing import Any


def check_number(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    integer: bool = False,
) -> None:
    """Raise ValueError unless ``value`` is a finite number (an int if ``integer``) within the bounds."""
    numeric = (isinstance(value, int) if integer else isinstance(value, (int, float))) and not isinstance(
        value, bool
    )
    ok = numeric and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    if ok:
        return
    if low is not None and high is not None:
        bounds = f"in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    elif low is not None:
        bounds = f"{'>' if low_open else '>='} {low}"
    elif high is not None:
        bounds = f"{'<' if high_open else '<='} {high}"
    else:
        bounds = "finite"
    kind = "an integer" if integer else "a number"
    # The kind is named only when the value is not of it (a float where an int belongs, a string, NaN).
    what = bounds if numeric and math.isfinite(value) else f"{kind} {bounds}".replace(" finite", "")
    raise ValueError(f"{name} must be {what}, got {value!r}")
