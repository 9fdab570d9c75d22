# TorchRL DiscreteSACLoss with double critics (GDRS).
name: sac
alpha: 0.05
learn_alpha: false
lr_alpha: 3.0e-4
target_entropy_fraction: 0.2
tau: 0.005
num_critics: 2         # critics that the targets and the actor combine by critic_combine (the paper's double critics); 1: no minimum
critic_combine: min    # min: the critics' minimum per option in the targets and the actor's loss (the paper's) | mean: their average
critic_pairs: none     # none: Q(s, a) the per-branch sum (the paper's) | flight: plus a value per pair of options of move, altitude or duration with any branch | all: of every two branches (modules/pairwise.py)
