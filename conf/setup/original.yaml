# @package _global_
# The report's set-up as it ran, in one word (`setup=original`): its world, its protocol, its Khepera.
defaults:
  - override /protocol: original
  - override /morphology: khepera
