# @package _global_
# Paper Fig. 6: energy efficiency against the GTs' maximum power, per method (one panel per K).
figure:
  name: fig6_power
  title: "Fig. 6: energy efficiency vs P_max"
  kind: sweep
  metric: eta
  x: env.p_max_mw
  x_label: "maximum transmit power P_max (mW)"
  y_label: "energy efficiency eta (kbit/J)"
  series: [method]
  panels: env.num_gts
  labels: {env.num_gts: K}
  params: [env.p_max_mw, env.num_gts]
