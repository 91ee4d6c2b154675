# @package _global_
# A run that finishes in a few minutes on 2 cores, for trying the tool (not for conclusions): 30
# genomes, 2 runs each, 500 steps (50 simulated seconds), 15 generations.
scale: quick
generations: 15
neat:
  population_size: 30
evaluator:
  runs: 2
task:
  max_steps: 500
