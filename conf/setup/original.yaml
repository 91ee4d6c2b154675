# @package _global_
# The report's set-up as it ran, in one word (`setup=original`): its protocol on its own 6-input Khepera
# (morphology=khepera-original). Add world=original for its simulator. With method=neatm the start
# morphology stays NEAT-M's minimal one (conf/config.yaml puts `setup` before `method`).
defaults:
  - override /protocol: original
  - override /morphology: khepera-original
