# @package _global_
# Paper Fig. 9: energy efficiency of GDRS and PPORS against the UAV's CPU frequency f_u, one panel per B.
figure:
  name: fig9_fu_b
  title: "Fig. 9: energy efficiency vs UAV CPU frequency"
  kind: sweep
  metric: eta
  x: env.f_uav
  x_label: "UAV CPU frequency f_u (kcycles/s)"
  y_label: "energy efficiency eta (kbit/J)"
  series: [method]
  panels: env.bandwidth_hz
  labels: {env.bandwidth_hz: "B (Hz)"}
  params: [env.f_uav, env.bandwidth_hz]
