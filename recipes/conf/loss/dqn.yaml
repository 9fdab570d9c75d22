# TorchRL DQNLoss with branch-decomposed Q-values (DQNRS).
name: dqn
double_dqn: false
eps_init: 1.0
eps_end: 0.05
eps_steps: 20000
tau: 0.005
