# @package _global_
# A run that finishes in a few minutes on 2 cores, for trying the tool (not for conclusions): 40
# genomes, 2 runs each, 1,000 steps (100 simulated seconds), 20 generations.
scale: quick
generations: 20
neat:
  population_size: 40
evaluator:
  runs: 2
task:
  max_steps: 1000
