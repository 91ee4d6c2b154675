# The report's grid (section 4.3): 3 experiments x 2 methods x 10 seeds = 60 runs.
#   python -m neatm.train -m -cd sweeps -cn report_grid            (basic launcher: one run after another)
# Add scale=quick to try it small; see docs/training.md for joblib, SLURM (submitit) and Ray launchers.
defaults:
  - config
  - _self_

# The runs' `sweep` tag (python -m analysis.compare --sweep ...); tracking.sweep=... names another study.
tracking:
  sweep: report-grid

hydra:
  sweep:
    dir: multirun/report-grid/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${task.name}-${method}-s${seed}
  sweeper:
    params:
      +experiment: exp1,exp2,exp3
      method: neat,neatm
      seed: range(10)
