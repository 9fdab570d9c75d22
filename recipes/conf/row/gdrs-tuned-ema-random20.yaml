# @package _global_
# Study row gdrs-tuned-ema-random20: agent=gdrs_tuned loss.num_critics=2 loss.critic_combine=min collector.init_random_steps=2000 (gdrs.py).
# the averaged tuned GDRS after 20 / 50 episodes of uniform random actions (no updates in them)
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 2
  critic_combine: min
collector:
  init_random_steps: 2000
method:
  name: gdrs-tuned-ema-random20
  kind: train
