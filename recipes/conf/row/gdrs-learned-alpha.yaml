# @package _global_
# Study row gdrs-learned-alpha: loss.learn_alpha=true actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
loss:
  learn_alpha: true
actor:
  loss_noise: fixed
method:
  name: gdrs-learned-alpha
  kind: train
