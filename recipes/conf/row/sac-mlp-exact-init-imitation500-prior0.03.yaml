# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.03: sac-mlp-exact-init-imitation500-prior0.1 with
# loss.prior_weight=0.03 (gdrs.py), between the 0.1 that holds the warm start and the 0.01 that lets it move: the
# agent, warm-started from the 500-layout imitation policy, learns the motion alone (allocation=exact).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
allocation: exact
loss:
  prior_weight: 0.03
method:
  name: sac-mlp-exact-init-imitation500-prior0.03
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 11}
    - {table: warm_start_comparisons, order: 5, compare_with: sac-mlp-exact}
