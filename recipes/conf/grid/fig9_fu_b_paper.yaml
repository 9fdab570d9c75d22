# @package _global_
hydra:
  sweeper:
    params:
      method: gdrs,ppors,hover,dp
      env.f_uav: 100.0,200.0,300.0,400.0,500.0
      env.bandwidth_hz: 1.0e5,5.0e5,1.0e6
