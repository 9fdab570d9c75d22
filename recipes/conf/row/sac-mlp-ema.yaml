# @package _global_
# Study row sac-mlp-ema: actor=mlp eval.ema_decay=0.999 (gdrs.py).
# the averaged MLP actor
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
eval:
  ema_decay: 0.999
method:
  name: sac-mlp-ema
  kind: train
