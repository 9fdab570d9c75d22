# @package _global_
# Study row gdrs-T5-scale: actor.denoising_steps=5 actor.logit_scale=0.04 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  denoising_steps: 5
  logit_scale: 0.04
  loss_noise: fixed
method:
  name: gdrs-T5-scale
  kind: train
