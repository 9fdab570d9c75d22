config:
  env:
    num_gts: 3
    num_slots: 100
    area_x: 1000.0
    area_y: 1000.0
    grid_x: 10.0
    grid_y: 10.0
    h_min: 100.0
    h_max: 200.0
    h_step: 10.0
    t_max: 5.0
    n_duration: 5
    start_x: 0.0
    start_y: 0.0
    start_h: 200.0
    v_h_max: 10.0
    v_v_max: 10.0
    blade_power: 79.9
    induced_power: 88.6
    climb_power: 11.46
    tip_speed: 120.0
    induced_velocity: 4.03
    fuselage_drag: 0.6
    rotor_solidity: 0.05
    air_density: 1.225
    rotor_area: 0.503
    carrier_hz: 2400000000.0
    light_speed: 300000000.0
    los_alpha: 12.08
    los_beta: 0.11
    zeta_los_db: 1.6
    zeta_nlos_db: 23.0
    bandwidth_hz: 1000000.0
    noise_psd_dbm_hz: -174.0
    p_max_mw: 5.0
    num_submessages: 2
    split_ratios:
    - 0.5
    - 0.5
    power_levels:
    - 0.0
    - 0.25
    - 0.5
    - 0.75
    - 1.0
    r_min: 0.2
    f_gt: 5.0
    f_uav: 300.0
    task_cycles_range:
    - 500.0
    - 2500.0
    task_data_range:
    - 1000.0
    - 1500.0
    reward_scale: 1.0
    penalty_scale: 1.0
    penalty: 5.0
    rate_unit: 1000.0
    access: rsma
    decoding: priority
    layout: random
    gt_positions: null
    task_cycles: null
    task_data: null
    observe_tasks: true
  actor:
    name: diffusion
    denoising_steps: 5
    beta_min: 0.1
    beta_max: 10.0
    eval_seed: 0
    logit_scale: null
    learn_logit_scale: true
    loss_noise: fresh
    eps_tanh: true
    saturation_penalty: 1.0
    logit_bound: null
    ema_decay: 0.999
  loss:
    name: sac
    alpha: 0.05
    learn_alpha: false
    lr_alpha: 0.0003
    target_entropy_fraction: 0.2
    tau: 0.005
    num_critics: 2
    critic_combine: mean
    critic_pairs: none
  optim:
    lr_actor: 0.0005
    lr_critic: 0.0005
    gamma: 0.95
    updates_per_transition: 1.0
    n_steps: 1
  exp_name: null
  seed: 0
  env_seed: 1000
  population: 1
  device: cpu
  flush_denormals: true
  mish: fast
  episodes: 500
  num_envs: 8
  collector:
    steps_per_batch: 1
    init_random_steps: 0
  replay:
    size: 100000
    batch_size: 64
  eval:
    every_episodes: 50
    episodes: 20
    layout_seed: 0
    layouts: fixed
    noise_seeds: 4
    mode_draws: 16
    optimality: true
  logger:
    mode: disabled
    project: rsma-torchrl
    log_interval: 100
  checkpoint:
    every_episodes: 50
    snapshots: false
  resume: /work/run-c/results/generalisation/generalise/gdrs_tuned_envs8/checkpoint.pt
  results_dir: results/generalisation/generalise
  threads: 1
  chunk_episodes: 100
  method:
    name: gdrs_tuned_envs8
    kind: train
  figure:
    name: generalisation
    title: 'One policy, held-out layouts: final evaluation in % of each layout''s
      DP optimum'
    kind: generalisation
    params: []
    per_layout:
      sac_mlp: final/sac-mlp-paper
      gdrs_tuned: explore/gdrs-tuned-critics2-mean
  learning_dir: /work/run-c/results/learning
  profile:
    name: generalise
    dqn_eps_steps: 20000
processes:
- start_episode: 0
  commit: b79cc779fdc04dd89fa38b38a027f40bed8f7726
  dirty: false
  command:
  - experiments.py
  - figure=generalisation
  - profile=generalise
  - method=gdrs_tuned_envs8
  - population=1
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.14.1
- start_episode: 96
  commit: b79cc779fdc04dd89fa38b38a027f40bed8f7726
  dirty: false
  command:
  - experiments.py
  - figure=generalisation
  - profile=generalise
  - method=gdrs_tuned_envs8
  - population=1
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.14.1
- start_episode: 200
  commit: b79cc779fdc04dd89fa38b38a027f40bed8f7726
  dirty: false
  command:
  - experiments.py
  - figure=generalisation
  - profile=generalise
  - method=gdrs_tuned_envs8
  - population=1
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.14.1
- start_episode: 296
  commit: b79cc779fdc04dd89fa38b38a027f40bed8f7726
  dirty: false
  command:
  - experiments.py
  - figure=generalisation
  - profile=generalise
  - method=gdrs_tuned_envs8
  - population=1
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.14.1
- start_episode: 400
  commit: b79cc779fdc04dd89fa38b38a027f40bed8f7726
  dirty: false
  command:
  - experiments.py
  - figure=generalisation
  - profile=generalise
  - method=gdrs_tuned_envs8
  - population=1
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.14.1
