# @package _global_
# Study row ppors-paper: the recipe as it is (ppo.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- _self_
method:
  name: ppors-paper
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 5, part: final, what: "PPORS (`loss=ppo`)"}
    - {table: ranking, order: 3, over: dqnrs-paper, claim: "PPORS > DQNRS"}
    - {table: warm_start, order: 20}
    - {table: paper, order: 4, family: ppors}
