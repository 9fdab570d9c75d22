# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,hover
      seed: 0
