# @package _global_
# Study row sac-mlp-ema-critics1-pairs-flight: actor=mlp eval.ema_decay=0.999 loss.num_critics=1 loss.critic_pairs=flight (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
loss:
  num_critics: 1
  critic_pairs: flight
eval:
  ema_decay: 0.999
method:
  name: sac-mlp-ema-critics1-pairs-flight
  kind: train
