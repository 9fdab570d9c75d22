# @package _global_
# Study row sac-mlp-ema-critics2-mean: actor=mlp eval.ema_decay=0.999 loss.num_critics=2 loss.critic_combine=mean (gdrs.py).
# the MLP actor with the options of agent=gdrs_tuned that do not act on the chain: equal tuning
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
loss:
  num_critics: 2
  critic_combine: mean
eval:
  ema_decay: 0.999
method:
  name: sac-mlp-ema-critics2-mean
  kind: train
