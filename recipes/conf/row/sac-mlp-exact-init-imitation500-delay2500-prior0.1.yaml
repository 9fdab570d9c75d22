# @package _global_
# Study row sac-mlp-exact-init-imitation500-delay2500-prior0.1: sac-mlp-exact-init-imitation500-prior0.1 with
# optim.actor_delay=2500 (gdrs.py): the actor, warm-started from the 500-layout imitation policy, is held for the
# first 2,500 updates while the critics, from scratch, learn its values; it then learns the motion alone
# (allocation=exact), kept near the clone by 0.1 * KL(pi || pi_init).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
allocation: exact
optim:
  actor_delay: 2500
loss:
  prior_weight: 0.1
method:
  name: sac-mlp-exact-init-imitation500-delay2500-prior0.1
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 15}
