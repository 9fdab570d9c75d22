# @package _global_
# Study row sac-mlp-init-imitation500-prior0.1: actor=mlp env.observe_tasks=true init=<the 500-layout imitation
# policy> loss.prior_weight=0.1 (gdrs.py). As sac-mlp-init-imitation500-delay2500-prior0.1 without the actor's
# hold: the actor learns from the first update, kept near its start by 0.1 * KL(pi || pi_init) while its critics,
# from scratch, learn.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
loss:
  prior_weight: 0.1
method:
  name: sac-mlp-init-imitation500-prior0.1
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 5}
    - {table: warm_start_comparisons, order: 1, compare_with: sac-mlp-paper}
