# @package _global_
# Study row dqnrs-double: loss.double_dqn=true (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- _self_
loss:
  double_dqn: true
method:
  name: dqnrs-double
  kind: train
