# @package _global_
# DQNRS tuned with the learning study (the learning study's ablation, docs/study/ablation.md): 3-step TD targets.
# Everything else is the paper's.
defaults:
  - override /loss: dqn
optim:
  n_steps: 3
