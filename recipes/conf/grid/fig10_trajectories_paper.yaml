# @package _global_
population: 1           # one layout (figure.seed's): a single job per method
hydra:
  sweeper:
    params:
      method: gdrs,ppors,dqnrs,gdrs_random,centroid,dp
      seed: 0
