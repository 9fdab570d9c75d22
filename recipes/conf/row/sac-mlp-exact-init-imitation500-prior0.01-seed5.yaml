# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.01-seed5: sac-mlp-exact-init-imitation500-prior0.01 with training
# seed 5 (seed=5 env_seed=0: the same layouts 0-4, other weights and draws) (gdrs.py): the agent, warm-started from
# the 500-layout imitation policy, learns the motion alone (allocation=exact), kept near the clone by 0.01 * KL(pi ||
# pi_init).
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
seed: 5
env_seed: 0
method:
  name: sac-mlp-exact-init-imitation500-prior0.01-seed5
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 10}
    - {table: warm_start_comparisons, order: 4, compare_with: sac-mlp-exact}
