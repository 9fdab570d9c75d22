# PPORS: the gdrs recipe's config with the clipped PPO loss and an MLP policy.
defaults:
  - gdrs
  - override loss: ppo
  - override actor: mlp
  - _self_
