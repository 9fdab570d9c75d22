# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,gdno,gdfd,hover,dp
      env.num_slots: 50,100,150
