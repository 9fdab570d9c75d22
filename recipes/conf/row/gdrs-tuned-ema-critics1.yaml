# @package _global_
# Study row gdrs-tuned-ema-critics1: agent=gdrs_tuned loss.num_critics=1 loss.critic_combine=min (gdrs.py).
# agent=gdrs_tuned with one critic, as it was
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 1
  critic_combine: min
method:
  name: gdrs-tuned-ema-critics1
  kind: train
