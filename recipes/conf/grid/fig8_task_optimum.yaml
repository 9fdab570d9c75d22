# @package _global_
# Fig. 8 at the optimum: eta of the DP optimum vs the task data size, under RSMA, NOMA and FDMA.
figure:
  series: [env.access]
  params: [env.task_data_range, env.access]
hydra:
  sweeper:
    params:
      method: dp
      env.access: rsma,noma,fdma
      env.task_data_range: "[500.0,1000.0],[1000.0,1500.0],[1500.0,2000.0],[2000.0,2500.0],[2500.0,3000.0]"
