# @package _global_
# Regime map axis: the task work range C_k (kcycles); the other parameters at the default scenario's.
axis: env.task_cycles_range
hydra:
  sweeper:
    params:
      method: dp,centroid,hover,greedy
      env.task_cycles_range: "[500.0,1000.0],[500.0,2500.0],[2000.0,4000.0]"
