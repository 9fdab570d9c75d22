# @package _global_
# Study row ppors-init-imitation: loss=ppo actor=mlp env.observe_tasks=true init=<the imitation policy> (ppo.py).
# PPORS per layout, its policy starting from the one cloned from the DP's optimum on 200 other layouts
# (recipes/imitate.py, seed 0; no demonstration of the layout itself), its value network from scratch: the warm
# start of issue 47 with the on-policy agent, whose clipped updates move the policy in small steps.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp/seed_0/policy.pt
method:
  name: ppors-init-imitation
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 19}
    - {table: warm_start_comparisons, order: 11, compare_with: ppors-paper}
