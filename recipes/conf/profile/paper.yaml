# @package _global_
# Paper profile: the paper's scale, 500 episodes with one gradient step per transition, 5 seeds,
# evaluation every 50 episodes, offline wandb beside the CSVs.
profile:
  name: paper
  dqn_eps_steps: 20000
# The 5 seeds 0..4 of a grid point run as one population job (member i: seed i); for one job per
# seed instead: population=1 seed=0,1,2,3,4.
population: 5
# Mish in closed form with its own backward: the same function to float rounding, 4-23 % faster
# in the README's benchmarks (modules/activations.py); mish=torch for torch's nn.Mish.
mish: fast
episodes: 500
optim:
  updates_per_transition: 1.0
eval:
  optimality: true      # return / the DP optimum of each run's own scenario and layout (seconds a solve, cached)
  every_episodes: 50
checkpoint:
  every_episodes: 50
logger:
  mode: offline
hydra:
  sweeper:
    params:
      seed: 0
