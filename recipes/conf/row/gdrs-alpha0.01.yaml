# @package _global_
# Study row gdrs-alpha0.01: loss.alpha=0.01 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
loss:
  alpha: 0.01
actor:
  loss_noise: fixed
method:
  name: gdrs-alpha0.01
  kind: train
