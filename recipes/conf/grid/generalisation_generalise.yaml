# @package _global_
# The cross-layout policies of the tuned GDRS and the MLP-actor SAC, and the centroid heuristic on the same layouts.
hydra:
  sweeper:
    params:
      method: centroid,sac_mlp,gdrs_tuned
