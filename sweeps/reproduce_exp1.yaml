# Table 13's experiment-1 row reproduced: both methods (NEAT on the fixed Khepera, NEAT-M from the minimal
# morphology) under both set-ups, at the report's scale (population 100, 5 runs of 10,000 steps; table 12),
# stopping at fitness 110 (table 12) or after 40 generations (the report's runs converged "after a few",
# section 4.3.1; 40 bounds the cost of one that does not). Every run is scored on 20 held-out layouts at the
# end (evaluator.heldout_layouts), which the report's protocol could not see.
#
# The study (8 runs): 3 seeds of each method under setup=original, 1 of each under setup=report:
#   python -m neatm.train -m -cd sweeps -cn reproduce_exp1 setup=original 'seed=range(3)'
#   python -m neatm.train -m -cd sweeps -cn reproduce_exp1 setup=report seed=0
# A study stopped part-way (a killed job, the end of an allocation) goes on with the same commands plus
# `resume=auto hydra.sweep.dir=<the study's folder>`: stopped jobs resume from their checkpoints, finished
# ones are left alone. Then `python -m analysis.sensitivity` scores the champions with each set-up switch
# flipped, and `python -m analysis.reproduce` writes docs/reproduction.md from the store.
defaults:
  - config
  - experiment: exp1
  - _self_

generations: 40
stop_fitness: 110.0
tracking:
  sweep: reproduce-exp1

hydra:
  sweep:
    dir: multirun/reproduce-exp1/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:runtime.choices.setup}-${method}-s${seed}
  sweeper:
    params:
      setup: original,report
      method: neat,neatm
      seed: range(3)
