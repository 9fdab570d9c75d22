# Evaluate a trained agent (policy=checkpoint checkpoint=PATH: a training checkpoint or an imitation run's policy
# file) or a fixed reference policy
# (policy=random: uniform random actions; policy=hover: hover at the start, offload all at full power;
# policy=centroid: the centroid heuristic; policy=greedy / policy=dp: solved for the layout)
# on deterministic episodes; writes metrics.json and trajectory.png to the run directory.
defaults:
  - env: default
  - _self_

policy: checkpoint
checkpoint: null
seed: 0               # env seed: the training layout for env.layout=fixed (use the training seed)
episodes: 4           # evaluation copies, stepped together
layout_seed: 100000   # held-out layouts when the scenario has layout=random
layouts: drawn        # layout=random: drawn (one draw of `episodes` layouts seeded layout_seed) | fixed (the fixed layout of each seed layout_seed .. + episodes - 1)
deterministic: true
mode_draws: null      # a diffusion checkpoint's deterministic action over N chain runs (eval.mode_draws); null: its own
exact_allocation: false  # keep the policy's motion, solve each slot's offloading and powers exactly there
optimality: true      # also report return / the DP optimum of the layout (solved once and cached; seconds for the default area)
device: cpu

hydra:
  run:
    dir: runs/evaluate/${now:%Y-%m-%d_%H-%M-%S}
  callbacks:
    output_dir:  # refuses a hydra.run.dir / hydra.sweep.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
