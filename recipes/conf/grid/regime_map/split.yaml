# @package _global_
# Regime map axis: RSMA's split ratios mu (unequal: the DP's full enumeration, about a minute a layout); the other parameters at the default scenario's.
axis: env.split_ratios
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.split_ratios: "[0.5,0.5],[0.25,0.75]"
