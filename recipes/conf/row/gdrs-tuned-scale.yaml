# @package _global_
# Study row gdrs-tuned-scale: agent=gdrs_tuned eval.ema_decay=0 loss.num_critics=2 loss.critic_combine=min actor.logit_scale=0.04 (gdrs.py).
# evaluated by the mode
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
actor:
  logit_scale: 0.04
loss:
  num_critics: 2
  critic_combine: min
eval:
  ema_decay: 0
method:
  name: gdrs-tuned-scale
  kind: train
