"""The world presets as SimConfigs outside Hydra: ``world_config("original" | "report" | "neatm")``.

The presets are the Hydra group ``conf/world`` (``world=original`` / ``world=report``, and ``neatm``:
every field at its default); this reads the same files, so scripts (replay, benchmarks, tests) and
training runs get identical values.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf

from .config import SimConfig

WORLDS = ("original", "report", "neatm")
_CONF = Path(__file__).resolve().parents[2] / "conf" / "world"


def world_config(name: str, **overrides: dict) -> SimConfig:
    """The SimConfig of preset ``name`` (conf/world/NAME.yaml), with overrides per part, e.g.
    ``world_config("original", drive={"shuffled_order": False})``."""
    if name not in WORLDS:
        raise ValueError(f"unknown world {name!r}: use one of {list(WORLDS)}")
    preset = OmegaConf.load(_CONF / f"{name}.yaml").get("sim", {})
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), preset, overrides)
    return OmegaConf.to_object(merged)
