# @package _global_
# Study row gdrs-scale: actor.logit_scale=0.04 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  logit_scale: 0.04
  loss_noise: fixed
method:
  name: gdrs-scale
  kind: train
