# @package _global_
# Regime map axis: the task data range D_k (kbit); the other parameters at the default scenario's.
axis: env.task_data_range
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.task_data_range: "[500.0,1000.0],[1000.0,1500.0],[2000.0,2500.0]"
