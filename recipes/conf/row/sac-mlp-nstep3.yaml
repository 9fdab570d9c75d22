# @package _global_
# Study row sac-mlp-nstep3: actor=mlp optim.n_steps=3 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
optim:
  n_steps: 3
method:
  name: sac-mlp-nstep3
  kind: train
