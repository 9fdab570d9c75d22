# @package _global_
# Study row dqnrs-nstep3: optim.n_steps=3 (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- _self_
optim:
  n_steps: 3
method:
  name: dqnrs-nstep3
  kind: train
