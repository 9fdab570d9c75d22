# @package _global_
# Study row sac-mlp-bound3: actor=mlp actor.logit_bound=3 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
actor:
  logit_bound: 3
method:
  name: sac-mlp-bound3
  kind: train
