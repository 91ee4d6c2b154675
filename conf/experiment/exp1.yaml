# @package _global_
# Experiment 1 (table 5): 15 small resources, no cooperation needed.
task:
  name: exp1
  n_small: 15
  n_medium: 0
  n_large: 0
