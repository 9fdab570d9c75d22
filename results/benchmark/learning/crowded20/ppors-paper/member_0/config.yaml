config:
  env:
    num_gts: 20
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
    layout: fixed
    gt_positions: null
    task_cycles: null
    task_data: null
    observe_tasks: false
  actor:
    name: mlp
    logit_bound: null
  loss:
    name: ppo
    steps_per_batch: 1000
    epochs: 10
    minibatch_size: 64
    clip_epsilon: 0.2
    entropy_coeff: 0.01
    critic_coeff: 0.5
    gae_lambda: 0.95
    max_grad_norm: 0.5
  optim:
    lr_actor: 0.0005
    lr_critic: 0.0005
    gamma: 0.95
    updates_per_transition: 1.0
    n_steps: 1
    actor_delay: 0
  replay:
    size: 100000
    batch_size: 64
  collector:
    steps_per_batch: 1
    init_random_steps: 0
  eval:
    every_episodes: 25
    episodes: 4
    layout_seed: 100000
    layouts: drawn
    noise_seeds: 4
    mode_draws: 1
    ema_decay: 0.0
    optimality: true
    at_start: false
    keep_best: false
  checkpoint:
    every_episodes: 25
    snapshots: false
  logger:
    mode: disabled
    project: rsma-torchrl
    log_interval: 100
  seed: 0
  env_seed: 5000
  population: 1
  device: cpu
  threads: 1
  flush_denormals: true
  mish: fast
  episodes: 500
  num_envs: 1
  resume: null
  exp_name: null
  init: null
  allocation: agent
  results_dir: results/benchmark/learning/crowded20
  chunk_episodes: 100
  method:
    name: ppors-paper
    kind: train
    tables:
    - table: headline
      order: 5
      part: final
      what: PPORS (`loss=ppo`)
    - table: ranking
      order: 3
      over: dqnrs-paper
      claim: PPORS > DQNRS
    - table: warm_start
      order: 20
    - table: paper
      order: 4
      family: ppors
  figure:
    name: study_final
    title: 'final: deterministic evaluations in % of the DP optimum'
    kind: optimality
    params: []
    references: []
    pairs:
    - - gdrs-tuned
      - gdrs-paper-fixed-noise
    - - gdrs-fresh-saturation-penalty
      - gdrs-paper-fixed-noise
    - - gdrs-paper
      - sac-mlp-paper
    - - gdrs-paper
      - ppors-paper
    - - gdrs-paper
      - gdrs-paper-fixed-noise
    - - gdrs-paper-fixed-noise
      - sac-mlp-paper
    - - gdrs-paper-fixed-noise
      - ppors-paper
    - - gdrs-bound3
      - sac-mlp-bound3
    - - gdrs-nstep3
      - sac-mlp-nstep3
    - - gdrs-critics1
      - sac-mlp-critics1
    - - gdrs-nstep3-scale
      - sac-mlp-nstep3
    - - gdrs-nstep3-scale
      - gdrs-nstep3
    - - gdrs-T5
      - sac-mlp-paper
    - - gdrs-learned-alpha
      - sac-mlp-paper
    - - gdrs-T5-fixed-scale0.1
      - sac-mlp-paper
    - - gdrs-T5-fixed-scale0.1
      - gdrs-T5
    - - gdrs-tuned
      - sac-mlp-paper
    - - gdrs-tuned
      - gdrs-T5
    - - gdrs-fresh-saturation-penalty
      - sac-mlp-paper
    - - gdrs-fresh-saturation-penalty
      - gdrs-tuned
    - - gdrs-tuned-ema-critics1-seed5
      - gdrs-tuned-ema-critics1
    - - gdrs-tuned-ema-critics1-seed10
      - gdrs-tuned-ema-critics1
    - - sac-mlp-ema-critics1-seed5
      - sac-mlp-ema-critics1
    - - sac-mlp-ema-critics1-seed10
      - sac-mlp-ema-critics1
    - - gdrs-tuned-critics2-mean-seed5
      - gdrs-tuned-critics2-mean
    - - gdrs-tuned-critics2-mean-seed10
      - gdrs-tuned-critics2-mean
    - - gdrs-tuned-critics4-mean-seed5
      - gdrs-tuned-critics4-mean
    - - gdrs-tuned-critics4-mean-seed10
      - gdrs-tuned-critics4-mean
    - - gdrs-tuned-ema-critics1-seed5
      - sac-mlp-ema-critics1-seed5
    - - gdrs-tuned-ema-critics1-seed10
      - sac-mlp-ema-critics1-seed10
    - - gdrs-tuned-pairs-flight
      - gdrs-tuned-ema-critics1
    - - sac-mlp-ema-critics1-pairs-flight
      - sac-mlp-ema-critics1
    - - gdrs-tuned-pairs-flight
      - sac-mlp-ema-critics1-pairs-flight
    - - gdrs-tuned-critics2-mean
      - gdrs-tuned-ema-critics1
    - - gdrs-tuned-critics2-mean
      - sac-mlp-ema-critics1
    - - gdrs-tuned-critics2-mean-seed5
      - gdrs-tuned-ema-critics1-seed5
    - - gdrs-tuned-critics2-mean-seed5
      - sac-mlp-ema-critics1-seed5
    - - gdrs-tuned-critics2-mean-seed10
      - gdrs-tuned-ema-critics1-seed10
    - - gdrs-tuned-critics2-mean-seed10
      - sac-mlp-ema-critics1-seed10
    - - gdrs-tuned-critic-lr2.5e-4-seed5
      - gdrs-tuned-ema-critics1-seed5
    - - sac-mlp-ema-critics2-mean
      - sac-mlp-ema-critics1
    - - gdrs-tuned-critics2-mean
      - sac-mlp-ema-critics2-mean
    - - gdrs-tuned-critics4-mean-seed10
      - gdrs-tuned-critics2-mean-seed10
    - - gdrs-tuned-critics4-mean-seed10
      - gdrs-tuned-ema-critics1-seed10
    - - gdrs-tuned-critics4-mean
      - gdrs-tuned-critics2-mean
  profile:
    name: final
    dqn_eps_steps: 20000
  family:
    name: crowded20
processes:
- start_episode: 0
  commit: f0933e1456c32f1d6a3619ebb60e88ff2014bfda
  dirty: false
  command:
  - experiments.py
  - figure=study
  - profile=final
  - family=crowded20
  - row=ppors-paper
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.15.0
- start_episode: 100
  commit: f0933e1456c32f1d6a3619ebb60e88ff2014bfda
  dirty: false
  command:
  - experiments.py
  - figure=study
  - profile=final
  - family=crowded20
  - row=ppors-paper
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.15.0
- start_episode: 200
  commit: f0933e1456c32f1d6a3619ebb60e88ff2014bfda
  dirty: false
  command:
  - experiments.py
  - figure=study
  - profile=final
  - family=crowded20
  - row=ppors-paper
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.15.0
- start_episode: 300
  commit: f0933e1456c32f1d6a3619ebb60e88ff2014bfda
  dirty: false
  command:
  - experiments.py
  - figure=study
  - profile=final
  - family=crowded20
  - row=ppors-paper
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.15.0
- start_episode: 400
  commit: f0933e1456c32f1d6a3619ebb60e88ff2014bfda
  dirty: false
  command:
  - experiments.py
  - figure=study
  - profile=final
  - family=crowded20
  - row=ppors-paper
  - threads=1
  torch: 2.13.0+cpu
  torchrl: 0.15.0
