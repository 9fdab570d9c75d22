# @package _global_
# Study row gdrs-paper: the recipe as it is (gdrs.py).
# the paper's GDRS: fresh chain noise in every loss evaluation
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
method:
  name: gdrs-paper
  kind: train
