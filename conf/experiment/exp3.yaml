# @package _global_
# Experiment 3 (table 5): 5 medium, 10 large; cooperation is always required.
task:
  name: exp3
  n_small: 0
  n_medium: 5
  n_large: 10
