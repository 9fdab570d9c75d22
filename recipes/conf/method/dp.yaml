# @package _global_
# Reference solver: the exact DP optimum over (altitude, cell, slot) for the run's fixed layout
# (rsma_torchrl.solvers; about 5 min for K = 3 on this 2-core CPU).
method:
  name: dp
  kind: reference
  discount: 1.0
