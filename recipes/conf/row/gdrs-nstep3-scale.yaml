# @package _global_
# Study row gdrs-nstep3-scale: optim.n_steps=3 actor.logit_scale=0.04 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
optim:
  n_steps: 3
actor:
  logit_scale: 0.04
  loss_noise: fixed
method:
  name: gdrs-nstep3-scale
  kind: train
