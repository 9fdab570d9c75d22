# @package _global_
# Paper Fig. 8: energy efficiency against the task data size D_k (x: the midpoint of its uniform range).
figure:
  name: fig8_task
  title: "Fig. 8: energy efficiency vs task data size"
  kind: sweep
  metric: eta
  x: env.task_data_range_mid
  x_label: "task data size D_k, midpoint of its range (kbit)"
  y_label: "energy efficiency eta (kbit/J)"
  series: [method]
  params: [env.task_data_range]
