# @package _global_
# Fig. 7 at the optimum: eta of the DP optimum vs the number of slots N, under RSMA, NOMA and FDMA.
figure:
  series: [env.access]
  params: [env.num_slots, env.access]
hydra:
  sweeper:
    params:
      method: dp
      env.access: rsma,noma,fdma
      env.num_slots: 50,75,100,125,150
