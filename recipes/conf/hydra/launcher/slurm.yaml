# Slurm through the Hydra submitit launcher (pip install -e .[slurm]), sized for one paper-profile job:
# a GDRS run of 500 episodes takes about 45 min on 2 CPU cores (README, Benchmarks).
# Set the partition and account of your cluster, e.g. hydra.launcher.partition=cpu.
defaults:
  - submitit_slurm
  - _self_

timeout_min: 180
cpus_per_task: 2
mem_gb: 8
