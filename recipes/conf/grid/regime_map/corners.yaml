# @package _global_
# Regime map corners: scarce bandwidth and a slow UAV server together (B = 0.1 MHz, f_u = 100 kcycles/s), at
# K = 3, 4, 5 terminals.
axis: corners
env:
  bandwidth_hz: 1.0e5
  f_uav: 100.0
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.num_gts: 3,4,5
