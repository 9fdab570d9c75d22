# The paper's experiments: one multirun per figure. The training config is gdrs.yaml's; on top of it
#   method  (conf/method/):  which agent or reference policy a job runs
#   figure  (conf/figure/):  what is plotted (metric, x axis, series) and which parameters a job records
#   profile (conf/profile/): the scale (episodes, updates, seeds)
#   grid    (conf/grid/<figure>_<profile>.yaml): the sweep, methods x parameters x seeds
defaults:
  - gdrs
  - method: gdrs
  - figure: fig3_methods
  - profile: quick
  - grid: ${figure}_${profile}
  - override hydra/launcher: basic
  - _self_

results_dir: results/${profile.name}
threads: null          # torch CPU threads per job; null: torch's default. Set 1 with a parallel launcher.

hydra:
  mode: MULTIRUN
  sweep:
    dir: ${abspath:runs}/experiments/${figure.name}/${profile.name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
  callbacks:
    aggregate:
      _target_: rsma_torchrl.experiments.callbacks.AggregateFigure
      out_dir: ${results_dir}
  job:
    chdir: false
