# @package _global_
# Paper Fig. 10: each method's 3D UAV trajectory on one layout (the fixed layout of figure.seed).
figure:
  name: fig10_trajectories
  title: "Fig. 10: UAV trajectories"
  kind: trajectory
  metric: eta
  seed: 0
  series: [method]
  params: []
