# @package _global_
# One policy for every layout: each training episode draws new GT positions and tasks (env.layout=random) from
# the generators of env seeds 1000.. and the policy observes the task sizes (env.observe_tasks); every member is
# evaluated on the held-out fixed layouts of seeds 0..19 (eval.layouts=fixed), each against its own DP optimum.
# Layouts 0..4 are those of the per-layout runs in results/learning/, the comparison of
# rsma_torchrl/experiments/generalisation.py (results/generalisation/, RESULTS.md).
figure:
  name: generalisation
  title: "One policy, held-out layouts: final evaluation in % of each layout's DP optimum"
  kind: generalisation
  params: []
  # per-layout runs of the same agent (results/learning/<part>/<row>/member_<i>: layout i), per method
  per_layout:
    sac_mlp: final/sac-mlp-paper
    gdrs_tuned: explore/gdrs-tuned-critics2-mean
env:
  layout: random
  observe_tasks: true
env_seed: 1000
eval:
  layouts: fixed
  layout_seed: 0
  episodes: 20
results_dir: results/generalisation/${path_name:profile.name,${profile.name}}
learning_dir: ${abspath:results/learning}   # where the per-layout runs are
hydra:
  sweep:
    dir: ${abspath:${results_dir}}
    subdir: ${path_name:method.name,${method.name}}
