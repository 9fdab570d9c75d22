# The paper's experiments: one multirun per figure. The training config is gdrs.yaml's; on top of it
#   method  (conf/method/):  which agent or reference policy a job runs
#   figure  (conf/figure/):  what is plotted (metric, x axis, series) and which parameters a job records
#   profile (conf/profile/): the scale (episodes, updates, seeds)
#   grid    (conf/grid/<figure>_<profile>.yaml): the sweep, methods x parameters x seeds
#   row     (conf/row/):     a configuration of the learning study (figure=study), as a method of its own
#   family  (conf/family/):  a benchmark family's scenario and held-out layouts (figure=study: per-layout runs on it)
defaults:
  - gdrs
  - _self_
  - method: gdrs
  - figure: fig3_methods
  - profile: quick
  - grid: ${figure}_${profile}
  - row: null
  - family: null
  - override hydra/launcher: basic

results_dir: results/${path_name:profile.name,${profile.name}}
threads: null          # torch CPU threads per job; null: torch's default. Set 1 with a parallel launcher.
chunk_episodes: null   # train in processes of this many episodes, each resuming the last; a job whose directory
                       # holds a checkpoint continues it, one whose eval.json is at the budget is skipped; null: all at once

hydra:
  mode: MULTIRUN
  sweep:
    dir: ${abspath:runs}/experiments/${path_name:figure.name,${figure.name}}/${path_name:profile.name,${profile.name}}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
  callbacks:
    output_dir:  # refuses a hydra.sweep.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
    aggregate:
      _target_: rsma_torchrl.experiments.callbacks.AggregateFigure
      out_dir: ${results_dir}
  job:
    chdir: false
