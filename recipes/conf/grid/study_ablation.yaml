# @package _global_
# The study's ablation part: its rows (each continues its run directory, or is skipped when done).
hydra:
  sweeper:
    params:
      row: gdrs-paper-fixed-noise,gdrs-bound3,gdrs-nstep3,gdrs-alpha0.2,gdrs-critics1,gdrs-learned-alpha,gdrs-nstep3-critics1,gdrs-nstep3-learned-alpha,sac-mlp-paper,sac-mlp-nstep3,sac-mlp-critics1,dqnrs-paper,dqnrs-nstep3,dqnrs-double,ppors-paper,ppors-batch250,ppors-ent0
