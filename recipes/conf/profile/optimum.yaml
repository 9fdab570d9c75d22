# @package _global_
# Optimum profile: no training. The exact DP optimum (method dp) of every grid point on 5 layouts, the 5
# members of each job (member i: seed i, its own layout); the grids sweep env.access beside the figure's x, so
# the system's claims are judged at the optimum, paired by layout (results/optimum/, RESULTS.md).
profile:
  name: optimum
  dqn_eps_steps: 800     # unused (no training); every profile sets it
population: 5
eval:
  episodes: 1            # the DP policy is deterministic and the layout fixed: one episode is its return
  optimality: false      # the dp method's return is the optimum
logger:
  mode: disabled
hydra:
  sweeper:
    params:
      seed: 0
