# Section 4.3.2's follow-up: standard NEAT on the best NEAT-M morphologies of experiments 2 and 3,
# each evolved in both experiments, 10 seeds: 2 experiments x 2 morphologies x 10 seeds = 40 runs.
# First pick the morphologies from the grid's runs:
#   mkdir -p morphologies
#   python -m analysis.select_morphology --case exp2 --sweep report-grid --out morphologies/exp2-best.json
#   python -m analysis.select_morphology --case exp3 --sweep report-grid --out morphologies/exp3-best.json
# then:
#   python -m neatm.train -m -cd sweeps -cn fixed_morphology
# Other files: morphology.name=a.json,b.json on the command line replaces the list below.
defaults:
  - config
  - override /morphology: file
  - _self_

method: neat
# The runs' `sweep` tag (python -m analysis.compare --sweep ...); tracking.sweep=... names another study.
tracking:
  sweep: fixed-morphology

hydra:
  sweep:
    dir: multirun/fixed-morphology/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      +experiment: exp2,exp3
      morphology.name: morphologies/exp2-best.json,morphologies/exp3-best.json
      seed: range(10)
