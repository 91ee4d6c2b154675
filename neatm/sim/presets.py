"""The two worlds as SimConfigs outside Hydra: ``world_config("original" | "report")``.

The presets are the Hydra group ``conf/world`` (``world=original`` / ``world=report``); this reads the
same files, so scripts (replay, benchmarks, tests) and training runs get identical values.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf

from .config import SimConfig

WORLDS = ("original", "report")
_CONF = Path(__file__).resolve().parents[2] / "conf" / "world"


def world_config(name: str, **overrides) -> SimConfig:
    """The SimConfig of preset ``name`` (conf/world/NAME.yaml), with field overrides."""
    if name not in WORLDS:
        raise ValueError(f"unknown world {name!r}: use one of {list(WORLDS)}")
    preset = OmegaConf.load(_CONF / f"{name}.yaml").get("sim", {})
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), preset, overrides)
    return OmegaConf.to_object(merged)
