# @package _global_
# PPORS: TorchRL's ClipPPOLoss + GAE with an MLP policy, RSMA with Proposition 1's order.
defaults:
  - override /loss: ppo
  - override /actor: mlp
method:
  name: ppors
  kind: train
