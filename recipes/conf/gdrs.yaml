# GDRS: discrete SAC with the diffusion actor on the default scenario, the paper's hyperparameters.
# Swap the agent from the command line: loss=dqn, loss=ppo, actor=mlp (SAC ablation).
# GDRS-Random / GDFD / GDNO: env.decoding=random / env.access=fdma / env.access=noma.
# The env, actor, loss and optim groups are typed configs, each field documented where it is defined:
# envs/config.py (ScenarioConfig) and objectives/configs.py (DiffusionActorConfig, MlpActorConfig,
# SacLossConfig, DqnLossConfig, PpoLossConfig, OptimConfig).
defaults:
  - env: default
  - actor: diffusion
  - loss: sac
  - optim: default
  - _self_
  - agent: null        # a named tuned configuration, e.g. agent=gdrs_tuned (recipes/conf/agent/); null: the paper's

exp_name: null         # name of the CSV / wandb run; null: the agent's name (gdrs-diffusion, gdrs-mlp, dqnrs, ppors)
seed: 0                # the agent's weights, exploration and replay sampling; and the env's unless env_seed is set
env_seed: null         # the env's seed (its layout and tasks); null: seed. Keep it and change seed for another training seed
population: 1          # independent agents trained at once, member i with seed + i and env_seed + i (outputs in member_<i>/)
device: cpu
flush_denormals: true  # flush denormal floats to zero during training (about 20 % of a trained GDRS update)
mish: torch            # torch: nn.Mish | fast: the same function in closed form with its own backward (modules/activations.py)
episodes: 500          # training episodes in total (over all num_envs copies)
num_envs: 1            # copies of the scenario stepped together by the collector
collector:
  steps_per_batch: 1   # env steps (per copy) between two rounds of updates
  init_random_steps: 0 # env steps (per copy) of uniform random actions before learning
replay:
  size: 100000
  batch_size: 64
eval:
  every_episodes: 50   # evaluate at the first batch end at or after every multiple of this many episodes
  episodes: 4          # evaluation copies; held-out layouts from layout_seed when env.layout=random
  layout_seed: 100000
  layouts: drawn       # env.layout=random's held-out layouts: drawn (one draw of `episodes` layouts seeded layout_seed) | fixed (the fixed layout of each seed layout_seed .. layout_seed + episodes - 1); seeds the training uses are refused
  noise_seeds: 4       # diffusion actor: also evaluate with eval_seed + 1..4 and report the mean over the 5 noise seeds
  mode_draws: 1        # diffusion actor's deterministic action: 1, the argmax of one chain run (eval_seed's noise); N > 1, the policy's per-branch mode over N runs
  optimality: true     # also report return / DP optimum of the eval placements (solved once, cached in ~/.cache/rsma-torchrl)
logger:
  mode: offline        # offline | online | disabled (CSV is always written)
  project: rsma-torchrl
  log_interval: 100    # updates between two logged means of the update scalars
checkpoint:
  every_episodes: 50
  snapshots: false     # also keep every checkpoint's weights in snapshots/ (recipes/diagnose.py plots them over training)
resume: null           # path of a checkpoint.pt to continue from

hydra:
  run:
    dir: runs/${hydra:job.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
  job:
    chdir: false
