# @package _global_
# DQNRS tuned with the same study: n-step TD targets.
defaults:
  - override /loss: dqn
optim:
  n_steps: 3
