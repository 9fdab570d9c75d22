# @package _global_
actor:
  denoising_steps: 3     # the micro profile's chain (gdrs jobs; the actor group of an MLP method has no chain)
population: 1           # one layout (figure.seed's): a single job per method
hydra:
  sweeper:
    params:
      method: gdrs,hover
      seed: 0
