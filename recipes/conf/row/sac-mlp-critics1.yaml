# @package _global_
# Study row sac-mlp-critics1: actor=mlp loss.num_critics=1 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
loss:
  num_critics: 1
method:
  name: sac-mlp-critics1
  kind: train
