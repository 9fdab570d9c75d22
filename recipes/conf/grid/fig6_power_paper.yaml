# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,gdno,gdfd,ppors,dqnrs,hover,centroid,dp
      env.p_max_mw: 1.0,2.0,3.0,4.0,5.0
      env.num_gts: 3,5
