# @package _global_
# The report's set-up as it ran, in one word (`setup=original`): its simulator (world=original), its
# protocol (protocol=original) and its own 6-input Khepera (morphology=khepera-original). With
# method=neatm the start morphology stays NEAT-M's minimal one (conf/config.yaml puts `setup` before
# `method`).
defaults:
  - override /world: original
  - override /protocol: original
  - override /morphology: khepera-original
