# One policy for every layout, learned from the exact optimum (recipes/imitate.py): behaviour cloning of the DP's
# optimal episodes on many layouts, then DAgger with the DP as the expert; judged on held-out layouts against each
# one's optimum. The imitation section is rsma_torchrl.imitation.config.ImitationConfig, each field documented there.
defaults:
  - env: default
  - actor: mlp
  - imitation: default
  - _self_

env:
  observe_tasks: true  # a policy for every layout observes each GT's task (C_k, D_k), as the cross-layout RL runs do
seed: 0                # the policy's initial weights, the minibatches and the sampled DAgger rounds
mish: fast             # the actor's Mish: fast (closed form) or torch
threads: 1             # torch's CPU threads; null: torch's default
processes: 1           # > 1: every layout's allocation table solved first in this many worker processes
ray_address: null      # or as Ray tasks on this cluster ('local' starts one; the ray extra), into the one DP cache

hydra:
  run:
    dir: runs/imitate/${now:%Y-%m-%d_%H-%M-%S}
  callbacks:
    output_dir:  # refuses a hydra.run.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
