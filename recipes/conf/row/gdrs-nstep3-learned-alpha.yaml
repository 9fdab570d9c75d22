# @package _global_
# Study row gdrs-nstep3-learned-alpha: optim.n_steps=3 loss.learn_alpha=true actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
optim:
  n_steps: 3
loss:
  learn_alpha: true
actor:
  loss_noise: fixed
method:
  name: gdrs-nstep3-learned-alpha
  kind: train
