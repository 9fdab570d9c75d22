# @package _global_
# Study row gdrs-T5: actor.denoising_steps=5 actor.loss_noise=fixed (gdrs.py).
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  denoising_steps: 5
  loss_noise: fixed
method:
  name: gdrs-T5
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: references, order: 2, parts: [explore, screen]}
