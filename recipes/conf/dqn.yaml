# DQNRS: the gdrs recipe's config with the DQN loss.
defaults:
  - gdrs
  - override loss: dqn
  - _self_
