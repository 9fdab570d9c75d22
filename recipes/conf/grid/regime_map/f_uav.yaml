# @package _global_
# Regime map axis: the UAV server's CPU rate f_u (kcycles/s); the other parameters at the default scenario's.
axis: env.f_uav
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.f_uav: 100.0,300.0,500.0,1000.0
