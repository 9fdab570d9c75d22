# @package _global_
# The MLP-actor SAC (method sac_mlp) stepping 8 copies of the scenario per collector call: with env.layout=random,
# 8 layouts at once in every batch of transitions, at the same budget of episodes and updates per transition.
defaults:
  - override /actor: mlp
num_envs: 8
method:
  name: sac_mlp_envs8
  kind: train
