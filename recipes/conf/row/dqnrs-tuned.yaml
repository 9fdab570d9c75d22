# @package _global_
# Study row dqnrs-tuned: agent=dqnrs_tuned (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- override /agent: dqnrs_tuned
- _self_
method:
  name: dqnrs-tuned
  kind: train
