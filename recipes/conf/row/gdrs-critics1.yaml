# @package _global_
# Study row gdrs-critics1: loss.num_critics=1 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
loss:
  num_critics: 1
actor:
  loss_noise: fixed
method:
  name: gdrs-critics1
  kind: train
