# @package _global_
# A run that finishes in a few minutes on 2 cores, for trying the tool (not for conclusions).
scale: quick
generations: 10
neat:
  population_size: 20
evaluator:
  runs: 2
task:
  max_steps: 300
