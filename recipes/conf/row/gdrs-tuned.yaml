# @package _global_
# Study row gdrs-tuned: agent=gdrs_tuned eval.ema_decay=0 loss.num_critics=2 loss.critic_combine=min eval.mode_draws=1 (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 2
  critic_combine: min
eval:
  ema_decay: 0
  mode_draws: 1
method:
  name: gdrs-tuned
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: references, order: 3, parts: [explore, screen]}
