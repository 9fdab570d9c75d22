# @package _global_
# Fig. 6 at the optimum: eta of the DP optimum vs P_max for K = 2..4, under RSMA, NOMA and FDMA (K = 5 is
# exact too, about 2 min a layout at one thread: env.num_gts=5 adds it).
figure:
  series: [env.access]
  params: [env.p_max_mw, env.num_gts, env.access]
hydra:
  sweeper:
    params:
      method: dp
      env.access: rsma,noma,fdma
      env.p_max_mw: 1.0,2.0,3.0,4.0,5.0
      env.num_gts: 2,3,4
