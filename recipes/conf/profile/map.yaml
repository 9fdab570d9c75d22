# @package _global_
# Map profile: no training. Each job evaluates one method (the DP optimum or a heuristic) on the layouts of seeds
# 0..9 (its 10 members, member i: seed i), each in % of its layout's exact optimum (the regime map,
# figure=regime_map; results/benchmark/).
profile:
  name: map
  dqn_eps_steps: 800     # unused (no training); every profile sets it
population: 10
eval:
  episodes: 1            # every method here is deterministic and the layout fixed: one episode is its return
  optimality: true       # return / the DP optimum of the member's layout (solved once, cached)
logger:
  mode: disabled
hydra:
  sweeper:
    params:
      seed: 0
