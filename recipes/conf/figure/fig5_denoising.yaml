# @package _global_
# Paper Fig. 5: GDRS's final reward against the diffusion steps T, one line per number of GTs K.
figure:
  name: fig5_denoising
  title: "Fig. 5: GDRS reward vs denoising steps"
  kind: sweep
  metric: return
  x: actor.denoising_steps
  x_label: "denoising steps T"
  y_label: "evaluation episode reward"
  series: [env.num_gts]
  labels: {env.num_gts: K}
  params: [actor.denoising_steps, env.num_gts]
