# @package _global_
# Generalisation profile: the paper's budget of one per-layout run (500 episodes of 100 slots, one update per
# transition), spent on random layouts; 3 training seeds in one population job, trained in chunks of 100 episodes
# (a stopped job continues from its checkpoint); an evaluation on the held-out layouts every 50 episodes.
profile:
  name: generalise
  dqn_eps_steps: 20000
population: 3
episodes: 500
chunk_episodes: 100
mish: fast
eval:
  every_episodes: 50
  optimality: true
checkpoint:
  every_episodes: 50
logger:
  mode: disabled
hydra:
  sweeper:
    params:
      seed: 0
