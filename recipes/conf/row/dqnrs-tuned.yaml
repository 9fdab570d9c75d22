# @package _global_
# Study row dqnrs-tuned: agent=dqnrs_tuned (dqn.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /loss: dqn
- override /agent: dqnrs_tuned
- _self_
method:
  name: dqnrs-tuned
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 8, part: final, what: "DQNRS tuned (`agent=dqnrs_tuned`)"}
