# @package _global_
# Study row gdrs-bound3: actor.logit_bound=3 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  logit_bound: 3
  loss_noise: fixed
method:
  name: gdrs-bound3
  kind: train
