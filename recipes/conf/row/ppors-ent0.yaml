# @package _global_
# Study row ppors-ent0: loss.entropy_coeff=0 (ppo.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- _self_
loss:
  entropy_coeff: 0
method:
  name: ppors-ent0
  kind: train
