# @package _global_
# Study row gdrs-tuned-critics2-mean: agent=gdrs_tuned loss.num_critics=2 loss.critic_combine=mean (gdrs.py).
# two critics averaged (loss.critic_combine=mean) instead of one: agent=gdrs_tuned as it is now
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /agent: gdrs_tuned
- _self_
loss:
  num_critics: 2
  critic_combine: mean
method:
  name: gdrs-tuned-critics2-mean
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: headline, order: 3, part: explore, what: "tuned GDRS (`agent=gdrs_tuned`)"}
    - {table: ranking, order: 7, over: sac-mlp-paper, claim: "tuned GDRS > the MLP-actor SAC"}
    - {table: ranking, order: 8, over: ppors-paper, claim: "tuned GDRS > PPORS"}
