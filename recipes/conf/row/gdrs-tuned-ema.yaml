# @package _global_
# Study row gdrs-tuned-ema: agent=gdrs_tuned loss.num_critics=2 loss.critic_combine=min (gdrs.py).
# the mode of the averaged actor
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 2
  critic_combine: min
method:
  name: gdrs-tuned-ema
  kind: train
