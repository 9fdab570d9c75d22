# @package _global_
# Study row gdrs-T5-fixed-scale0.1-raw-eps: actor.denoising_steps=5 actor.logit_scale=0.1 actor.learn_logit_scale=false actor.eps_tanh=false actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  denoising_steps: 5
  logit_scale: 0.1
  learn_logit_scale: false
  eps_tanh: false
  loss_noise: fixed
method:
  name: gdrs-T5-fixed-scale0.1-raw-eps
  kind: train
