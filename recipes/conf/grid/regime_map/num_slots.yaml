# @package _global_
# Regime map axis: the episode's slots N; the other parameters at the default scenario's.
axis: env.num_slots
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.num_slots: 50,100,150
