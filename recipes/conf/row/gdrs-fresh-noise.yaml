# @package _global_
# Study row gdrs-fresh-noise: actor.loss_noise=fresh (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  loss_noise: fresh
method:
  name: gdrs-fresh-noise
  kind: train
