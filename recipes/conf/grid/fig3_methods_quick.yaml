# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,ppors,dqnrs,gdrs_random,hover,centroid
