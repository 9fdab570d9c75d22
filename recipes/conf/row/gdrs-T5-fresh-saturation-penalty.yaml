# @package _global_
# Study row gdrs-T5-fresh-saturation-penalty: actor.denoising_steps=5 actor.loss_noise=fresh actor.saturation_penalty=1 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  denoising_steps: 5
  loss_noise: fresh
  saturation_penalty: 1
method:
  name: gdrs-T5-fresh-saturation-penalty
  kind: train
