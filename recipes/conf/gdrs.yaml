# GDRS: discrete SAC with the diffusion actor on the default scenario, the paper's hyperparameters.
# Swap the agent from the command line: loss=dqn, loss=ppo actor=mlp, actor=mlp (SAC ablation).
# GDRS-Random / GDFD / GDNO: env.decoding=random / env.access=fdma / env.access=noma.
# Every section below the run's own fields is a typed config, each field documented where it is defined:
# envs/config.py (ScenarioConfig), objectives/configs.py (DiffusionActorConfig, MlpActorConfig, SacLossConfig,
# DqnLossConfig, PpoLossConfig, OptimConfig) and trainers/sections.py (ReplayConfig, CollectorConfig, EvalConfig,
# CheckpointConfig, LoggerConfig).
defaults:
  - env: default
  - actor: diffusion
  - loss: sac
  - optim: default
  - section/replay@replay: default
  - section/collector@collector: default
  - section/eval@eval: default
  - section/checkpoint@checkpoint: default
  - section/logger@logger: default
  - _self_
  - agent: null        # a named tuned configuration, e.g. agent=gdrs_tuned (recipes/conf/agent/); null: the paper's

exp_name: null         # name of the CSV / wandb run; null: the agent's name (gdrs-diffusion, gdrs-mlp, dqnrs, ppors)
seed: 0                # the agent's weights, exploration and replay sampling; and the env's unless env_seed is set
env_seed: null         # the env's seed (its layout and tasks); null: seed. Keep it and change seed for another training seed
population: 1          # independent agents trained at once, member i with seed + i and env_seed + i (outputs in member_<i>/)
device: cpu
threads: 1             # torch's intra-op CPU threads; null: torch's default (one per core). 1 is fastest for these small
                       # networks, alone and on a shared machine (README); 2+ pays only for large batched env rollouts
flush_denormals: true  # flush denormal floats to zero during training (about 20 % of a trained GDRS update)
mish: torch            # torch: nn.Mish | fast: the same function in closed form with its own backward (modules/activations.py)
chain: autograd        # how the diffusion actor's chain takes its gradient: autograd (torch's, step by step) | fused: one
                       # hand-written backward over the T steps (modules/fused_chain.py), the same gradient up to float
                       # rounding, so not the autograd run to the bit; actor=diffusion with loss=sac only
episodes: 500          # training episodes in total (over all num_envs copies)
num_envs: 1            # copies of the scenario stepped together by the collector
resume: null           # path of a checkpoint.pt to continue from
init: null             # path of an imitation policy.pt (recipes/imitate.py): the actor (of every member) starts from its
                       # weights, the critics from scratch; its actor config must be this run's
allocation: agent      # agent: the agent picks every branch | exact: the env solves each slot's offloading and powers
                       # exactly where the agent's move, climb and duration take the UAV (solvers/exact_allocation.py),
                       # so the agent learns the motion alone; its own allocation branches are not used

hydra:
  run:
    dir: runs/${hydra:job.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
  callbacks:
    output_dir:  # refuses a hydra.run.dir / hydra.sweep.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
