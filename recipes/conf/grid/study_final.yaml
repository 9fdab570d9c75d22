# @package _global_
# The study's final part: its rows (each continues its run directory, or is skipped when done).
hydra:
  sweeper:
    params:
      row: gdrs-paper,gdrs-paper-fixed-noise,gdrs-tuned,gdrs-nstep3,gdrs-nstep3-scale,gdrs-T5,gdrs-learned-alpha,gdrs-T5-fixed-scale0.1,gdrs-fresh-saturation-penalty,sac-mlp-paper,sac-mlp-nstep3,dqnrs-paper,dqnrs-tuned,ppors-paper,ppors-tuned
