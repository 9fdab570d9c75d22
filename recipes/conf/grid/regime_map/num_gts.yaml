# @package _global_
# Regime map axis: the number of ground terminals K (K = 5: the DP's reduced enumeration, about 40 s a layout); the other parameters at the default scenario's.
axis: env.num_gts
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.num_gts: 2,3,4,5
