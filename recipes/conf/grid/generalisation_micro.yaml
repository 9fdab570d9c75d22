# @package _global_
# A seconds-long pass through the generalisation pipeline (tests).
hydra:
  sweeper:
    params:
      method: centroid,sac_mlp
      seed: 0
