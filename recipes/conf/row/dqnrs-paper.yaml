# @package _global_
# Study row dqnrs-paper: the recipe as it is (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- _self_
method:
  name: dqnrs-paper
  kind: train
