# @package _global_
# The MLP-actor discrete SAC with GDRS's tuning (the same options, so that the actor is the only difference).
defaults:
  - override /loss: sac
  - override /actor: mlp
optim:
  n_steps: 3
