# @package _global_
# GDRS tuned against the DP optimum (scripts/learning_study.py; RESULTS.md, "Keeping the tanh out of
# saturation"): a 5-step chain, fresh chain noise in every loss evaluation, and the penalty that keeps the
# chain's tanh out of saturation; evaluated with the policy's mode over 16 runs of the chain instead of the
# argmax of one run ("The deterministic action of a diffusion policy"). Everything else is the paper's. (The earlier tuned GDRS, 3-step targets,
# is `optim.n_steps=3`: gdrs-nstep3 in results/learning/final/.)
defaults:
  - override /loss: sac
  - override /actor: diffusion
actor:
  denoising_steps: 5
  loss_noise: fresh
  saturation_penalty: 1.0
eval:
  mode_draws: 16
