# @package _global_
# The tuned GDRS (method gdrs_tuned) stepping 8 copies of the scenario per collector call: with env.layout=random,
# 8 layouts at once in every batch of transitions, at the same budget of env steps and updates per transition.
defaults:
  - override /agent: gdrs_tuned
num_envs: 8
method:
  name: gdrs_tuned_envs8
  kind: train
