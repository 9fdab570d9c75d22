# @package _global_
# Study row gdrs-tuned-pairs-flight: agent=gdrs_tuned loss.num_critics=1 loss.critic_combine=min loss.critic_pairs=flight (gdrs.py).
# with a critic of the joint action: a value per pair of options of a flight branch and any other branch
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 1
  critic_combine: min
  critic_pairs: flight
method:
  name: gdrs-tuned-pairs-flight
  kind: train
