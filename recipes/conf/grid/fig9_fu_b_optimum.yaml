# @package _global_
# Fig. 9 at the optimum: eta of the DP optimum vs f_u, one panel per bandwidth B, under RSMA, NOMA and FDMA
# (f_u at three of the paper's five values).
figure:
  series: [env.access]
  params: [env.f_uav, env.bandwidth_hz, env.access]
hydra:
  sweeper:
    params:
      method: dp
      env.access: rsma,noma,fdma
      env.f_uav: 100.0,300.0,500.0
      env.bandwidth_hz: 1.0e5,5.0e5,1.0e6
