# @package _global_
# Study row gdrs-fresh-saturation-penalty: actor.loss_noise=fresh actor.saturation_penalty=1 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  loss_noise: fresh
  saturation_penalty: 1
method:
  name: gdrs-fresh-saturation-penalty
  kind: train
