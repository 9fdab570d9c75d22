# @package _global_
# Study row sac-mlp-ema-critics1-seed5: actor=mlp eval.ema_decay=0.999 loss.num_critics=1 seed=5 env_seed=0 (gdrs.py).
# the MLP actor with the moving average and one critic, as agent=gdrs_tuned had them then
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
loss:
  num_critics: 1
seed: 5
env_seed: 0
eval:
  ema_decay: 0.999
method:
  name: sac-mlp-ema-critics1-seed5
  kind: train
