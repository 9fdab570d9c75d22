# @package _global_
# Study row gdrs-paper: the recipe as it is (gdrs.py).
# the paper's GDRS: fresh chain noise in every loss evaluation
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
method:
  name: gdrs-paper
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 1, part: final, what: "GDRS as the paper samples it (`python recipes/gdrs.py`)", baseline: "the paper's GDRS"}
    - {table: ranking, order: 1, over: ppors-paper, claim: "GDRS > PPORS"}
    - {table: ranking, order: 2, over: dqnrs-paper, claim: "GDRS > DQNRS"}
    - {table: ranking, order: 4, over: sac-mlp-paper, claim: "GDRS > the MLP-actor SAC"}
    - {table: paper, order: 2, family: gdrs}
