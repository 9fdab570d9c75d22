# @package _global_
eval:
  optimality: true       # the default scenario on 5 layouts: 5 DP solves, cached
hydra:
  sweeper:
    params:
      method: gdrs,ppors,dqnrs,gdrs_random,hover,centroid,dp
