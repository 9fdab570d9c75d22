# @package _global_
# Study row sac-mlp-paper: actor=mlp (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
method:
  name: sac-mlp-paper
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 4, part: final, what: "discrete SAC with an MLP actor (`actor=mlp`)"}
    - {table: warm_start, order: 16}
    - {table: paper, order: 1, family: sac-mlp}
    - {table: references, order: 4, parts: [explore, screen]}
