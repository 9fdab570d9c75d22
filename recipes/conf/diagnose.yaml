# recipes/diagnose.py: a trained run against the exact DP of its layout.
run: null              # a run directory (single run, a population's run directory, or one member_<i>/)
replay_states: 4096    # replay rows diagnosed per agent, evenly spaced over the buffer
mode_draws: null       # GDRS: act by the policy's mode over N chain runs (eval.mode_draws); null: the run's own

hydra:
  run:
    dir: ${run}
  output_subdir: null
  callbacks:
    output_dir:  # refuses a hydra.run.dir / hydra.sweep.dir that is a file or cannot be written, naming it
      _target_: rsma_torchrl.trainers.output_dir.OutputDirCheck
  job:
    chdir: false
