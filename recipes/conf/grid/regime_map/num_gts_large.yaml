# @package _global_
# Regime map axis: many ground terminals, K = 8 to 20 (the frontier search; at K = 20 about 4 min a layout on one
# core), the other parameters at the default scenario's. Its own sweep directory, so that it merges into the map
# beside the num_gts axis (K = 2..5) instead of replacing it.
axis: env.num_gts
hydra:
  sweep:
    dir: ${abspath:runs}/experiments/regime_map/num_gts_large
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.num_gts: 8,10,15,20
