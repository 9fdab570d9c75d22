# @package _global_
# The study's screen part: its rows (each continues its run directory, or is skipped when done).
hydra:
  sweeper:
    params:
      row: gdrs-T5-scale,gdrs-T5-lr5e-5,gdrs-T5-fixed-scale0.1
figure:
  references:
    - gdrs-paper-fixed-noise
    - gdrs-T5
    - gdrs-tuned
    - sac-mlp-paper
