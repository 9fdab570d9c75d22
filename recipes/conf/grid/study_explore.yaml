# @package _global_
# The study's explore part: its rows (each continues its run directory, or is skipped when done).
hydra:
  sweeper:
    params:
      row: gdrs-tuned-ema-random20,gdrs-tuned-ema-random50,gdrs-tuned-ema-critics1,sac-mlp-ema-critics1,gdrs-tuned-pairs-flight,gdrs-tuned-critic-lr2.5e-4-seed5,gdrs-tuned-critics2-mean,sac-mlp-ema-critics2-mean,gdrs-tuned-ema-critics1-seed5,gdrs-tuned-ema-critics1-seed10,sac-mlp-ema-critics1-seed5,sac-mlp-ema-critics1-seed10,gdrs-tuned-critics2-mean-seed5,gdrs-tuned-critics2-mean-seed10,gdrs-tuned-critics4-mean-seed10
