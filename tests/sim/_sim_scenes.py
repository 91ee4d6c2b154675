"""Scripted scenes for the simulator tests (one world with given start poses): see neatm.sim.calibration."""

from neatm.sim.calibration import FAR, carry, drive, push, scene, speed_over, spin_rate, top_speed
from neatm.sim.presets import world_config as preset  # a conf/world preset, as a training run composes it

__all__ = ["FAR", "carry", "drive", "preset", "push", "scene", "speed_over", "spin_rate", "top_speed"]
