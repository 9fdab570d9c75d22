# @package _global_
# GDRS tuned against the DP optimum (scripts/learning_study.py ablation; RESULTS.md, "Learning against the
# DP optimum"): the paper's agent with n-step TD targets. Everything else is the paper's.
defaults:
  - override /loss: sac
  - override /actor: diffusion
optim:
  n_steps: 3
