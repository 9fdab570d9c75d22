# @package _global_
# Study row sac-mlp-exact-kept: sac-mlp-exact with eval.keep_best=true (gdrs.py): the agent from scratch, learning the
# motion alone (allocation=exact), keeps the policy of its best evaluation (kept.pt, kept_*), as the warm-started
# sac-mlp-exact-init-imitation500-prior0.03-kept rows do; the training is sac-mlp-exact's.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
allocation: exact
eval:
  keep_best: true
method:
  name: sac-mlp-exact-kept
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 18}
