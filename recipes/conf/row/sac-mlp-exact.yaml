# @package _global_
# Study row sac-mlp-exact: actor=mlp env.observe_tasks=true allocation=exact (gdrs.py), from scratch: the agent of
# sac-mlp-exact-init-imitation500-prior0.1 without its warm start (the same observation, the motion alone learned,
# the env solving each slot's offloading and powers).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
allocation: exact
method:
  name: sac-mlp-exact
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 17}
    - {table: warm_start_comparisons, order: 10, compare_with: sac-mlp-paper}
