# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,ppors,dqnrs,hover,dp
      env.task_data_range: "[500.0,1000.0],[1000.0,1500.0],[1500.0,2000.0]"
