# @package _global_
# The discrete SAC with an MLP actor (actor=mlp), everything else the paper's, as a method of a figure's grid.
defaults:
  - override /actor: mlp
method:
  name: sac_mlp
  kind: train
