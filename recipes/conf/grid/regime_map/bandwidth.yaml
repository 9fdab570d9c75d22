# @package _global_
# Regime map axis: the bandwidth B (Hz); the other parameters at the default scenario's.
axis: env.bandwidth_hz
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.bandwidth_hz: 1.0e5,3.0e5,1.0e6,3.0e6
