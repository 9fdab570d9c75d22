# @package _global_
# Study row gdrs-lr1e-4: optim.lr_actor=1e-4 optim.lr_critic=1e-4 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
optim:
  lr_actor: 0.0001
  lr_critic: 0.0001
actor:
  loss_noise: fixed
method:
  name: gdrs-lr1e-4
  kind: train
