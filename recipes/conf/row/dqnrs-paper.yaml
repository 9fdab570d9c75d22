# @package _global_
# Study row dqnrs-paper: the recipe as it is (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- _self_
method:
  name: dqnrs-paper
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 7, part: final, what: "DQNRS (`loss=dqn`)"}
    - {table: paper, order: 3, family: dqnrs}
