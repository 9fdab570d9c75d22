# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs
