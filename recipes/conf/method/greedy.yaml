# @package _global_
# Reference policy: the one-step greedy policy of the run's fixed layout, on the DP's allocation table (each slot the
# move, duration and allocation of the best immediate reward; no training).
method:
  name: greedy
  kind: reference
  discount: 1.0
