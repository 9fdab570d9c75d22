# @package _global_
# GDRS: discrete SAC with the diffusion actor, Proposition 1's decoding order, RSMA.
method:
  name: gdrs
  kind: train
