# @package _global_
# GDRS tuned against the DP optimum (scripts/learning_study.py; RESULTS.md, "Keeping the tanh out of
# saturation" and "One critic and a moving average"): a 5-step chain, fresh chain noise in every loss
# evaluation, the penalty that keeps the chain's tanh out of saturation, one critic (no minimum over two) and
# a moving average of the actor's weights for evaluation; evaluated with the policy's mode over 16 runs of the
# chain instead of the argmax of one run ("The deterministic action of a diffusion policy"). Everything else is
# the paper's. (Without the last two it is the study's gdrs-tuned row; the earlier tuned GDRS, 3-step targets,
# is `optim.n_steps=3`: gdrs-nstep3 in results/learning/final/.)
defaults:
  - override /loss: sac
  - override /actor: diffusion
actor:
  denoising_steps: 5
  loss_noise: fresh
  saturation_penalty: 1.0
  ema_decay: 0.999
loss:
  num_critics: 1
eval:
  mode_draws: 16
