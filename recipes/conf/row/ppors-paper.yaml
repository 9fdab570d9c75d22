# @package _global_
# Study row ppors-paper: the recipe as it is (ppo.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- _self_
method:
  name: ppors-paper
  kind: train
