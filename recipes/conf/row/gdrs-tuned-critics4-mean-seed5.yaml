# @package _global_
# Study row gdrs-tuned-critics4-mean-seed5: agent=gdrs_tuned loss.num_critics=4 loss.critic_combine=mean seed=5 env_seed=0 (gdrs.py).
# four critics averaged (its -seed10 row: the training seeds where two missed layout 2)
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 4
  critic_combine: mean
seed: 5
env_seed: 0
method:
  name: gdrs-tuned-critics4-mean-seed5
  kind: train
