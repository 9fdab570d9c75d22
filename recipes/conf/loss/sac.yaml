# TorchRL DiscreteSACLoss with double critics (GDRS).
name: sac
alpha: 0.05
learn_alpha: false
lr_alpha: 3.0e-4
target_entropy_fraction: 0.2
tau: 0.005
num_critics: 2         # critics whose per-option minimum the targets and the actor use (the paper's double critics); 1: no minimum
pairwise_rank: 0       # r > 0: critics of the joint action, per-option values plus pairwise option interactions of rank r (modules/pairwise.py); 0: the paper's per-branch sum
