# @package _global_
# Study row sac-mlp-init-imitation-delay2500: actor=mlp env.observe_tasks=true init=<the imitation policy>
# optim.actor_delay=2500 (gdrs.py). As sac-mlp-init-imitation, with the actor held for the first 2,500 updates
# (25 episodes) while the critics, from scratch, learn the cloned policy's values: without it the untrained critics'
# gradients pull the cloned actor below where it started.
# A row's name never changes meaning: tests/test_committed_runs.py resolves it against its committed runs.
defaults:
- override /actor: mlp
- _self_
env:
  observe_tasks: true
init: results/demonstrations/imitation-mlp/seed_0/policy.pt
optim:
  actor_delay: 2500
method:
  name: sac-mlp-init-imitation-delay2500
  kind: train
  tables:  # the committed tables this row is in (rsma_torchrl/analysis/row_tables.py)
    - {table: warm_start, order: 2}
