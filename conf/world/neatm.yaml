# @package _global_
# world=neatm: neatm's own world from before the two presets, every SimConfig field at its schema default
# (neatm/sim/config.py). Its name makes the world that many tests run on a named one; no study uses it.
world: neatm
