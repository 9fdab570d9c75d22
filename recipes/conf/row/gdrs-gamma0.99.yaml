# @package _global_
# Study row gdrs-gamma0.99: optim.gamma=0.99 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
optim:
  gamma: 0.99
actor:
  loss_noise: fixed
method:
  name: gdrs-gamma0.99
  kind: train
