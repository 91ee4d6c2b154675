"""Range checks for the config dataclasses: one rule and one message shape for every part.

A config declares each field's range beside it (``ranged``); its ``__post_init__`` calls
``check_fields``, which checks every declared range and turns enum fields' names into members, so that
a bad value (from Python or from Hydra, after ``OmegaConf.to_object``) fails before any work with a
message naming the field. What ties fields together a config checks with ``check_number`` itself.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import types
import typing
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


def ranged(default: Any, **bounds: Any) -> Any:
    """A dataclass field with ``default`` and its range, ``check_number``'s bounds (None passes)."""
    return dataclasses.field(default=default, metadata={"range": bounds})


def check_fields(config: Any, prefix: str = "") -> None:
    """Check every ``ranged`` field of dataclass ``config`` and make each enum field a member (a string
    from Python is taken as a member's value); the message names the field as ``prefix.name``."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        name, value = f"{prefix}.{f.name}" if prefix else f.name, getattr(config, f.name)
        kind = _enum(hints[f.name])
        if kind is not None and value is not None:
            try:
                object.__setattr__(config, f.name, kind(value))
            except ValueError:
                raise ValueError(f"{name} must be one of {[k.value for k in kind]}, got {value!r}") from None
        bounds = f.metadata.get("range")
        if bounds is not None and value is not None:
            check_number(name, value, **bounds)


def _enum(hint: Any) -> type[enum.Enum] | None:
    """The enum class of a field's type (``E`` or ``Optional[E]``), else None."""
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return hint
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return next(
            (a for a in typing.get_args(hint) if isinstance(a, type) and issubclass(a, enum.Enum)), None
        )
    return None
