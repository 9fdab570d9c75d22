# @package _global_
# Study row sac-mlp-paper: actor=mlp (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
method:
  name: sac-mlp-paper
  kind: train
