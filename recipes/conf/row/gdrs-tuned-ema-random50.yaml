# @package _global_
# Study row gdrs-tuned-ema-random50: agent=gdrs_tuned loss.num_critics=2 loss.critic_combine=min collector.init_random_steps=5000 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 2
  critic_combine: min
collector:
  init_random_steps: 5000
method:
  name: gdrs-tuned-ema-random50
  kind: train
