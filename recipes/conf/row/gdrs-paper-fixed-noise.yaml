# @package _global_
# Study row gdrs-paper-fixed-noise: actor.loss_noise=fixed (gdrs.py).
# the main job before 2026-12-21
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  loss_noise: fixed
method:
  name: gdrs-paper-fixed-noise
  kind: train
