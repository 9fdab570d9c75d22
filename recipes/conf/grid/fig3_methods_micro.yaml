# @package _global_
actor:
  denoising_steps: 3     # the micro profile's chain (gdrs jobs; the actor group of an MLP method has no chain)
hydra:
  sweeper:
    params:
      method: gdrs
