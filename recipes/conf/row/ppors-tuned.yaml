# @package _global_
# Study row ppors-tuned: agent=ppors_tuned (ppo.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: ppo
- override /actor: mlp
- override /agent: ppors_tuned
- _self_
method:
  name: ppors-tuned
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 6, part: final, what: "PPORS tuned (`agent=ppors_tuned`)"}
