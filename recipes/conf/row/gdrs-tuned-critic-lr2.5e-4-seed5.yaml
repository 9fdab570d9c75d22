# @package _global_
# Study row gdrs-tuned-critic-lr2.5e-4-seed5: agent=gdrs_tuned loss.num_critics=1 loss.critic_combine=min optim.lr_critic=2.5e-4 seed=5 env_seed=0 (gdrs.py).
# one critic on the training seeds of its -seed5 row, with half the critic's learning rate
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 1
  critic_combine: min
optim:
  lr_critic: 0.00025
seed: 5
env_seed: 0
method:
  name: gdrs-tuned-critic-lr2.5e-4-seed5
  kind: train
