# @package _global_
# Paper Fig. 4: GDRS's training reward under learning rates 1e-4, 5e-4, 1e-3 (actor and critic alike).
figure:
  name: fig4_lr
  title: "Fig. 4: GDRS training reward per learning rate"
  kind: curve
  metric: return
  smooth: 5
  x_label: "training episode"
  y_label: "episode reward (sum of slot rewards)"
  series: [optim.lr_actor]
  labels: {optim.lr_actor: lr}
  params: [optim.lr_actor]
