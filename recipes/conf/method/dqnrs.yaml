# @package _global_
# DQNRS: TorchRL's DQNLoss on branch-decomposed Q-values, epsilon-greedy, RSMA.
defaults:
  - override /loss: dqn
  - override /actor: mlp
method:
  name: dqnrs
  kind: train
loss:
  eps_steps: ${profile.dqn_eps_steps}
