# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,gdno,gdfd,hover,centroid,dp
      env.num_slots: 50,75,100,125,150
