# @package _global_
# Seconds per run: smoke tests and CI checks of the wiring only.
scale: tiny
generations: 3
neat:
  population_size: 6
evaluator:
  runs: 1
  heldout_layouts: 2
task:
  max_steps: 20
replay:
  steps: 20
