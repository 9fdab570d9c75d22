# @package _global_
# Study row gdrs-paper-fixed-noise: actor.loss_noise=fixed (gdrs.py).
# the main job before 2026-12-21
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
actor:
  loss_noise: fixed
method:
  name: gdrs-paper-fixed-noise
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 2, part: final, what: "GDRS with one fixed noise draw in the loss (the main job before 2026-12-21)"}
    - {table: ranking, order: 5, over: ppors-paper, claim: "GDRS (fixed loss noise) > PPORS"}
    - {table: ranking, order: 6, over: dqnrs-paper, claim: "GDRS (fixed loss noise) > DQNRS"}
    - {table: paper, order: 5, family: gdrs, when: {actor.name: diffusion, actor.loss_noise: fixed}}
    - {table: references, order: 1, parts: [explore, screen]}
