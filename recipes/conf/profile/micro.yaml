# @package _global_
# Micro profile (the tests): the whole launch -> runs -> aggregation path in seconds; not a result.
profile:
  name: micro
  dqn_eps_steps: 10
episodes: 2
env:
  num_slots: 10
replay:
  batch_size: 8
optim:
  updates_per_transition: 0.5
eval:
  every_episodes: 1000000
  episodes: 2
  optimality: false      # a smoke test of the pipeline: no DP solves
checkpoint:
  every_episodes: 1000000
logger:
  mode: disabled
hydra:
  sweeper:
    params:
      seed: 0,1
