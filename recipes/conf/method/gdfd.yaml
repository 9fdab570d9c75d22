# @package _global_
# GDFD: the GDRS agent under FDMA (B / K per GT, no interference).
method:
  name: gdfd
  kind: train
env:
  access: fdma
