# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.1-ema: sac-mlp-exact-init-imitation500-prior0.1 with
# loss.prior_weight=0.1 and eval.ema_decay=0.999 (gdrs.py): the agent, warm-started from the 500-layout imitation
# policy and learning the motion alone (allocation=exact), is evaluated with the moving average of its actor's
# weights (about the last 1,000 updates, ten episodes), which starts at the cloned weights.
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
eval:
  ema_decay: 0.999
method:
  name: sac-mlp-exact-init-imitation500-prior0.1-ema
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 7}
