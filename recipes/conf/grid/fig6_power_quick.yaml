# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,gdfd,ppors,dqnrs,hover,dp
      env.p_max_mw: 1.0,3.0,5.0
