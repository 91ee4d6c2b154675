# @package _global_
# NEAT-M (tables 9-11): controllers and sensor morphologies evolve together, every genome starting from
# `morphology` (the minimal one unless morphology=... says otherwise); morph.start_morphology copies it, and
# overriding the copy alone is refused.
defaults:
  - override /morphology: minimal
method: neatm
morph:
  start_morphology: ${morphology.name}
