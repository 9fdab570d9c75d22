# @package _global_
# Regime map axis: the minimum rate r_min of constraint C10; the other parameters at the default scenario's.
axis: env.r_min
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.r_min: 0.1,0.2,0.5,1.0
