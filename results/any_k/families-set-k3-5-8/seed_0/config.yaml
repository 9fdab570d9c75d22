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
    layout: fixed
    gt_positions: null
    task_cycles: null
    task_data: null
    observe_tasks: true
    observe_scenario: true
  actor:
    name: set
    width: 128
    logit_bound: null
  imitation:
    layouts: 40
    first_seed: 100000
    bc_steps: 3000
    dagger_rounds: 4
    dagger_steps: 3000
    dagger_rollout: alternate
    batch_size: 256
    lr: 0.001
    held_out_seed: 0
    held_out: 10
    validation: 0
    validation_seed: 90000
    num_gts:
    - 3
    - 5
    - 8
    families:
    - default
    - scarce
    - strict_rate
  seed: 0
  mish: fast
  threads: 1
  processes: 2
  ray_address: null
processes:
- start_episode: 0
  commit: 422250b7fc354e4c8b1efede987aef55ed1da093
  dirty: false
  command:
  - imitate.py
  - actor=set
  - env.observe_scenario=true
  - imitation.num_gts=[3,5,8]
  - imitation.families=[default,scarce,strict_rate]
  - imitation.layouts=40
  - imitation.held_out=10
  - processes=2
  - hydra.run.dir=/tmp/famrun/families-set-k3-5-8/seed_0
  torch: 2.13.0+cpu
  torchrl: 0.15.0
