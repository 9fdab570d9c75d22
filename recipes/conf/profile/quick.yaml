# @package _global_
# Quick profile: every figure on this 2-core CPU in at most 90 minutes all together (3 seeds, 20 episodes,
# one gradient step per 4 transitions, only the final evaluation, CSV logging only).
profile:
  name: quick
  dqn_eps_steps: 800     # DQNRS's epsilon decays over the first 40 % of the frames, as in the paper profile
# The 3 seeds 0..2 of a grid point run as one population job (member i: seed i); for one job per
# seed instead: population=1 seed=0,1,2.
population: 3
# Mish in closed form with its own backward: the same function to float rounding, 4-23 % faster
# in the README's benchmarks (modules/activations.py); mish=torch for torch's nn.Mish.
mish: fast
episodes: 20
optim:
  updates_per_transition: 0.25
eval:
  optimality: true      # return / the DP optimum of each run's own scenario and layout (seconds a solve, cached)
  every_episodes: 1000000
checkpoint:
  every_episodes: 1000000
logger:
  mode: disabled
hydra:
  sweeper:
    params:
      seed: 0
