# @package _global_
# Study row gdrs-T5-fresh-learned-alpha: actor.denoising_steps=5 actor.loss_noise=fresh loss.learn_alpha=true (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  denoising_steps: 5
  loss_noise: fresh
loss:
  learn_alpha: true
method:
  name: gdrs-T5-fresh-learned-alpha
  kind: train
