# Reference solvers on one scenario and layout (the env seed's fixed layout): exact DP over
# (altitude, cell, slot), the one-step greedy policy, the centroid heuristic, each replayed in
# RsmaMecEnv, and the decoding-order study. Writes reference.json, reference.csv, dp_trajectory.png,
# decoding_order.csv and decoding_order.png to out_dir (default: the Hydra run directory).
defaults:
  - env: default
  - _self_

seed: 0
discount: 1.0          # DP discount; 1.0 maximises the undiscounted episode return the env reports
study:
  samples: 2000
  split_ratios: [[0.5, 0.5], [0.2, 0.8]]
out_dir: null

hydra:
  run:
    dir: runs/reference/${now:%Y-%m-%d_%H-%M-%S}
  callbacks:
    output_dir:  # refuses a hydra.run.dir / hydra.sweep.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
