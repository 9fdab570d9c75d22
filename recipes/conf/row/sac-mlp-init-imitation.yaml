# @package _global_
# Study row sac-mlp-init-imitation: actor=mlp env.observe_tasks=true init=<the imitation policy> (gdrs.py).
# The MLP-actor SAC per layout, its actor starting from the policy cloned from the DP's optimum on 200 other layouts
# (recipes/imitate.py, seed 0; no demonstration of the layout itself), its critics from scratch: the warm start of
# issue 47. It observes the tasks, as the cloned policy does.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp/seed_0/policy.pt
method:
  name: sac-mlp-init-imitation
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 1}
