# @package _global_
# The learning study's ablation part (figure=study): 60 episodes, 3 layouts (one population job per row),
# an evaluation against the DP optimum every 10 episodes, trained in chunks of 60 episodes.
profile:
  name: ablation
  dqn_eps_steps: 20000
population: 3
episodes: 60
chunk_episodes: 60
mish: fast
eval:
  every_episodes: 10
  optimality: true
checkpoint:
  every_episodes: 10
logger:
  mode: disabled
