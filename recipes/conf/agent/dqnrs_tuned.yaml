# @package _global_
# DQNRS tuned with the learning study (scripts/learning_study.py ablation, RESULTS.md): 3-step TD targets.
# Everything else is the paper's.
defaults:
  - override /loss: dqn
optim:
  n_steps: 3
