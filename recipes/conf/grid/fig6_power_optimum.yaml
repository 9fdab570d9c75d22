# @package _global_
# Fig. 6 at the optimum: eta of the DP optimum vs P_max for K = 2..5, under RSMA, NOMA and FDMA.
figure:
  series: [env.access]
  params: [env.p_max_mw, env.num_gts, env.access]
hydra:
  sweeper:
    params:
      method: dp
      env.access: rsma,noma,fdma
      env.p_max_mw: 1.0,2.0,3.0,4.0,5.0
      env.num_gts: 2,3,4,5
