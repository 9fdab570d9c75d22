# @package _global_
# GDRS tuned against the DP optimum (the learning study, docs/study/: "Keeping the tanh out of
# saturation", "One critic and a moving average" and "Two critics averaged"): a 5-step chain, fresh chain
# noise in every loss evaluation, the penalty that keeps the chain's tanh out of saturation, two critics
# averaged (their mean, not the paper's minimum) and a moving average of the actor's weights for evaluation;
# evaluated with the policy's mode over 16 runs of the chain instead of the argmax of one run ("The
# deterministic action of a diffusion policy"). Everything else is the paper's. (With one critic it is the
# study's gdrs-tuned-ema-critics1 row, with the minimum of two and without the last two options its
# gdrs-tuned row; the earlier tuned GDRS, 3-step targets, is `optim.n_steps=3`: gdrs-nstep3 in
# results/learning/final/.)
defaults:
  - override /loss: sac
  - override /actor: diffusion
actor:
  denoising_steps: 5
  loss_noise: fresh
  saturation_penalty: 1.0
loss:
  num_critics: 2
  critic_combine: mean
eval:
  ema_decay: 0.999
  mode_draws: 16
