# The DP's optimal episodes on many layouts, and for contrast the centroid heuristic's and a random policy's, as a
# Minari dataset (recipes/demonstrations.py). Written to minari's datasets directory ($MINARI_DATASETS_PATH, else
# ~/.minari/datasets); load it with minari.load_dataset(dataset_id) or torchrl's
# MinariExperienceReplay(dataset_id, batch_size, load_from_local_minari=True).
defaults:
  - env: default
  - _self_
  - family: null       # family=<name> (conf/family/): a benchmark family's scenario, its dataset's id by default

env:
  observe_tasks: true  # the observation of a policy for every layout: each GT's task (C_k, D_k) too
dataset_id: null       # namespace/name-version, as minari names datasets; null: rsma-torchrl/<family>-optimal-v0
                       # (rsma-torchrl/default-optimal-v0 without a family)
layouts: 100           # the fixed layouts of env seeds first_seed .. first_seed + layouts - 1
first_seed: 100000     # rsma_torchrl.imitation.config.FIRST_DEMONSTRATION_SEED: no held-out or study layout's seed
policies: [dp, centroid, random]  # one episode of each per layout: the optimum, the heuristic, uniform random actions
seed: 0                # the random policy's actions
threads: 1

hydra:
  run:
    dir: runs/demonstrations/${now:%Y-%m-%d_%H-%M-%S}
  callbacks:
    output_dir:  # refuses a hydra.run.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
