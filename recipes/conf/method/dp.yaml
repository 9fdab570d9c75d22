# @package _global_
# Reference solver: the exact DP optimum over (altitude, cell, slot) for the run's fixed layout
# (rsma_torchrl.solvers; about 8 s for K = 3 at one thread, docs/benchmarks.md for K = 2..5).
method:
  name: dp
  kind: reference
  discount: 1.0
