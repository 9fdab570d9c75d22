# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.01: sac-mlp-exact-init-imitation500-prior0.1 with
# loss.prior_weight=0.01 (gdrs.py): the agent, warm-started from the 500-layout imitation policy, learns the motion
# alone (allocation=exact), kept near the clone by 0.01 * KL(pi || pi_init).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
allocation: exact
loss:
  prior_weight: 0.01
method:
  name: sac-mlp-exact-init-imitation500-prior0.01
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 9}
    - {table: warm_start_comparisons, order: 3, compare_with: sac-mlp-exact}
