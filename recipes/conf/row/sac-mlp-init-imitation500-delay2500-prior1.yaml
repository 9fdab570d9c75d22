# @package _global_
# Study row sac-mlp-init-imitation500-delay2500-prior1: actor=mlp env.observe_tasks=true init=<the 500-layout
# imitation policy> optim.actor_delay=2500 loss.prior_weight=1 (gdrs.py). The MLP-actor SAC per layout, its actor
# starting from the policy cloned from the DP's optimum on 500 other layouts, then DAgger (recipes/imitate.py
# imitation.layouts=500, seed 0; no demonstration of the layout itself), its critics from scratch; the actor held for
# the first 2,500 updates while the critics learn its values, then kept near its start by 1 * KL(pi || pi_init).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp-500/seed_0/policy.pt
optim:
  actor_delay: 2500
loss:
  prior_weight: 1.0
method:
  name: sac-mlp-init-imitation500-delay2500-prior1
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 3}
