# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs
      actor.denoising_steps: 10,20,30
      env.num_gts: 2,5
