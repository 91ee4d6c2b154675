# @package _global_
# Experiment 2 (table 5): 5 small, 5 medium, 5 large; cooperation pays but is not required.
task:
  name: exp2
  n_small: 5
  n_medium: 5
  n_large: 5
