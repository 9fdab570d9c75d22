# @package _global_
# GDRS-Random: the GDRS agent with a uniformly random SIC decoding order every slot.
method:
  name: gdrs_random
  kind: train
env:
  decoding: random
