# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.1: sac-mlp-init-imitation500-prior0.1 with allocation=exact
# (gdrs.py): the env solves each slot's offloading and powers where the agent's move, climb and duration take the
# UAV, so the agent, warm-started from the 500-layout imitation policy and kept near it by 0.1 * KL(pi || pi_init),
# learns the motion alone.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
allocation: exact
loss:
  prior_weight: 0.1
method:
  name: sac-mlp-exact-init-imitation500-prior0.1
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 6}
    - {table: warm_start_comparisons, order: 2, compare_with: sac-mlp-exact}
    - {table: warm_start_comparisons, order: 9, compare_with: sac-mlp-init-imitation500-prior0.1}
