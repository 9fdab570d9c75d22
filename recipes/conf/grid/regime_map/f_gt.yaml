# @package _global_
# Regime map axis: the terminals' CPU rate f_gt (kcycles/s); the other parameters at the default scenario's.
axis: env.f_gt
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.f_gt: 1.0,5.0,50.0,300.0
