# @package _global_
# Where learning pays: the centroid, hover and one-step greedy heuristics in % of the exact DP optimum over the
# scenario space, one axis at a time around the default scenario and a few joint corners (profile=map: the layouts
# of seeds 0..9). One multirun per axis, grid=regime_map/<axis>, each into <sweep root>/<axis>/; after each, the
# map over every axis run so far is written to results/benchmark/ (rsma_torchrl/experiments/regime_map.py).
#   bash scripts/run_regime_map.sh
figure:
  name: regime_map
  title: "Where learning pays: heuristics in % of the DP optimum"
  kind: regime
  params: [axis, env.num_gts, env.bandwidth_hz, env.f_uav, env.f_gt, env.p_max_mw, env.num_slots, env.area_x,
           env.task_data_range, env.task_cycles_range, env.split_ratios, env.r_min]
axis: default          # the grid's swept parameter (env.<field>), or corners
results_dir: results/benchmark
hydra:
  sweep:
    dir: ${abspath:runs}/experiments/regime_map/${axis}
