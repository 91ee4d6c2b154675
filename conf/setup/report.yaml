# @package _global_
# The report's reading in one word (`setup=report`), the counterpart of setup=original: the world the
# report's text describes (world=report), its protocol (protocol=report) and its Khepera III (table 4,
# figure 14c). These are also the defaults, so `setup=report` only makes a sweep over set-ups explicit.
# With method=neatm the start morphology stays NEAT-M's minimal one (conf/method/neatm.yaml).
defaults:
  - override /world: report
  - override /protocol: report
  - override /morphology: khepera
