# @package _global_
# PPORS tuned with the learning study (the learning study's ablation, docs/study/ablation.md): collection batches of
# 250 steps instead of 1,000, so the same budget gets four times the policy updates. Everything else is the paper's.
defaults:
  - override /loss: ppo
  - override /actor: mlp
loss:
  steps_per_batch: 250
