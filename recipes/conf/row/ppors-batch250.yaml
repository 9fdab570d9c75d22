# @package _global_
# Study row ppors-batch250: loss.steps_per_batch=250 (ppo.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- _self_
loss:
  steps_per_batch: 250
method:
  name: ppors-batch250
  kind: train
