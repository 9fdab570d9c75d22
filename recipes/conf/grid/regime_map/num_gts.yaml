# @package _global_
# Regime map axis: the number of ground terminals K (K = 5: about 40 s a layout when the map ran, by the reduced
# enumeration; 4 s by the frontier search now); the other parameters at the default scenario's.
axis: env.num_gts
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.num_gts: 2,3,4,5
