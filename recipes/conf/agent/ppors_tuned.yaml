# @package _global_
# PPORS tuned with the same study: shorter collection batches (more policy updates in the same budget).
defaults:
  - override /loss: ppo
  - override /actor: mlp
loss:
  steps_per_batch: 250
