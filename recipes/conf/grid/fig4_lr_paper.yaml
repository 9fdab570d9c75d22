# @package _global_
optim:
  lr_critic: ${optim.lr_actor}
hydra:
  sweeper:
    params:
      method: gdrs
      optim.lr_actor: 1.0e-4,5.0e-4,1.0e-3
