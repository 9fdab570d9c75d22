# @package _global_
# Paper Fig. 7: energy efficiency against the number of slots N under RSMA (GDRS), NOMA (GDNO), FDMA (GDFD).
figure:
  name: fig7_subslots
  title: "Fig. 7: energy efficiency vs number of slots N"
  kind: sweep
  metric: eta
  x: env.num_slots
  x_label: "number of slots N"
  y_label: "energy efficiency eta (kbit/J)"
  series: [method]
  params: [env.num_slots]
