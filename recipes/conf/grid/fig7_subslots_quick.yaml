# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,gdno,gdfd,hover
      env.num_slots: 50,100,150
