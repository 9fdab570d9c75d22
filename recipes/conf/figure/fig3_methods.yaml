# @package _global_
# Paper Fig. 3: training reward of GDRS, PPORS, DQNRS and GDRS-Random (reference policies as lines).
figure:
  name: fig3_methods
  title: "Fig. 3: training reward per method (default scenario)"
  kind: curve
  metric: return
  smooth: 5
  x_label: "training episode"
  y_label: "episode reward (sum of slot rewards)"
  series: [method]
  params: []
