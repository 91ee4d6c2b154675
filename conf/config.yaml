# neatm's root config: `python -m neatm.train +experiment=exp2 method=neatm` (see docs/training.md).
# Every part's values come from its typed schema (neatm.train.config.TrainConfig): the defaults are the
# report's values, so the group files below only say what differs. `--cfg job` prints the whole config.
# The experiment has no default on purpose: a run must say which task it is (+experiment=exp1|exp2|exp3).
defaults:
  - train_schema
  - morphology: khepera
  - protocol: report
  - world: report
  # a named set-up that chooses several groups at once (conf/setup/original.yaml): after the groups it
  # chooses, before `method`, so method=neatm's start morphology wins over the set-up's fixed one
  - setup: null
  - method: neat
  - evaluator: processes
  - tracking: mlflow
  - scale: paper
  # what a protocol sets for one method only (conf/protocol_method/<protocol>_<method>.yaml, if any)
  - optional protocol_method: ${protocol}_${method}
  - _self_

hydra:
  callbacks:
    # Creates the MLflow store and experiment once, before a multirun's jobs race to do it.
    prepare_store:
      _target_: neatm.track.store.PrepareStore
  job:
    name: train  # the job log is train.log (not __main__.log)
  help:
    app_name: python -m neatm.train
