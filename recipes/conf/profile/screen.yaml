# @package _global_
# The learning study's screen part (figure=study): 200 episodes, 5 layouts (one population job per row),
# an evaluation against the DP optimum every 25 episodes, trained in chunks of 100 episodes.
profile:
  name: screen
  dqn_eps_steps: 20000
population: 5
episodes: 200
chunk_episodes: 100
mish: fast
eval:
  every_episodes: 25
  optimality: true
checkpoint:
  every_episodes: 25
logger:
  mode: disabled
