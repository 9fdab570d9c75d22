# @package _global_
# Regime map axis: the terminals' power budget P_max (mW); the other parameters at the default scenario's.
axis: env.p_max_mw
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.p_max_mw: 1.0,3.0,5.0
