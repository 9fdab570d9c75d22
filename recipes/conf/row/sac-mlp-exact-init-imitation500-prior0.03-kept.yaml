# @package _global_
# Study row sac-mlp-exact-init-imitation500-prior0.03-kept: sac-mlp-exact-init-imitation500-prior0.03 with
# eval.keep_best=true (gdrs.py): each member keeps the policy of its best evaluation (every 25 episodes, the exact
# return of its own layout) in kept.pt, and reports it (kept_*); the training is that of the row without it.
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
eval:
  keep_best: true
method:
  name: sac-mlp-exact-init-imitation500-prior0.03-kept
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 10, part: final, policy: kept, what: "MLP-actor SAC warm-started from that policy, learning the motion alone (`allocation=exact`, `loss.prior_weight=0.03`), its best-evaluated policy kept (`eval.keep_best`)"}
    - {table: warm_start, order: 12}
    - {table: warm_start_comparisons, order: 6, compare_with: sac-mlp-exact-kept}
