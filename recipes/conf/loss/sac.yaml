# TorchRL DiscreteSACLoss with double critics (GDRS).
name: sac
alpha: 0.05
learn_alpha: false
lr_alpha: 3.0e-4
target_entropy_fraction: 0.2
tau: 0.005
