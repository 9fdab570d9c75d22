# @package _global_
# The learning study: each row (recipes/conf/row/) trains a population on the fixed layouts of seeds 0..P-1 with
# DP-optimality in every evaluation; the part (the profile: final, explore, ablation, screen) sets the budget.
# Every row writes to results/learning/<part>/<row>/ and continues it (from its checkpoint) or skips it (done);
# the aggregation writes the part's runs.csv, summary.csv and curves.png (rsma_torchrl.analysis.study).
figure:
  name: study_${profile.name}
  title: "${profile.name}: deterministic evaluations in % of the DP optimum"
  kind: optimality
  params: []
  references: []    # rows of results/learning/final read at this part's episode budget and compared, paired
  # (row, the row it is compared with), paired by layout, beside each row's paper configuration and the centroid
  pairs:
    - [gdrs-tuned, gdrs-paper-fixed-noise]
    - [gdrs-fresh-saturation-penalty, gdrs-paper-fixed-noise]
    - [gdrs-paper, sac-mlp-paper]
    - [gdrs-paper, ppors-paper]
    - [gdrs-paper, gdrs-paper-fixed-noise]
    - [gdrs-paper-fixed-noise, sac-mlp-paper]
    - [gdrs-paper-fixed-noise, ppors-paper]
    - [gdrs-bound3, sac-mlp-bound3]
    - [gdrs-nstep3, sac-mlp-nstep3]
    - [gdrs-critics1, sac-mlp-critics1]
    - [gdrs-nstep3-scale, sac-mlp-nstep3]
    - [gdrs-nstep3-scale, gdrs-nstep3]
    - [gdrs-T5, sac-mlp-paper]
    - [gdrs-learned-alpha, sac-mlp-paper]
    - [gdrs-T5-fixed-scale0.1, sac-mlp-paper]
    - [gdrs-T5-fixed-scale0.1, gdrs-T5]
    - [gdrs-tuned, sac-mlp-paper]
    - [gdrs-tuned, gdrs-T5]
    - [gdrs-fresh-saturation-penalty, sac-mlp-paper]
    - [gdrs-fresh-saturation-penalty, gdrs-tuned]
    - [gdrs-tuned-ema-critics1-seed5, gdrs-tuned-ema-critics1]
    - [gdrs-tuned-ema-critics1-seed10, gdrs-tuned-ema-critics1]
    - [sac-mlp-ema-critics1-seed5, sac-mlp-ema-critics1]
    - [sac-mlp-ema-critics1-seed10, sac-mlp-ema-critics1]
    - [gdrs-tuned-critics2-mean-seed5, gdrs-tuned-critics2-mean]
    - [gdrs-tuned-critics2-mean-seed10, gdrs-tuned-critics2-mean]
    - [gdrs-tuned-critics4-mean-seed5, gdrs-tuned-critics4-mean]
    - [gdrs-tuned-critics4-mean-seed10, gdrs-tuned-critics4-mean]
    - [gdrs-tuned-ema-critics1-seed5, sac-mlp-ema-critics1-seed5]
    - [gdrs-tuned-ema-critics1-seed10, sac-mlp-ema-critics1-seed10]
    - [gdrs-tuned-pairs-flight, gdrs-tuned-ema-critics1]
    - [sac-mlp-ema-critics1-pairs-flight, sac-mlp-ema-critics1]
    - [gdrs-tuned-pairs-flight, sac-mlp-ema-critics1-pairs-flight]
    - [gdrs-tuned-critics2-mean, gdrs-tuned-ema-critics1]
    - [gdrs-tuned-critics2-mean, sac-mlp-ema-critics1]
    - [gdrs-tuned-critics2-mean-seed5, gdrs-tuned-ema-critics1-seed5]
    - [gdrs-tuned-critics2-mean-seed5, sac-mlp-ema-critics1-seed5]
    - [gdrs-tuned-critics2-mean-seed10, gdrs-tuned-ema-critics1-seed10]
    - [gdrs-tuned-critics2-mean-seed10, sac-mlp-ema-critics1-seed10]
    - [gdrs-tuned-critic-lr2.5e-4-seed5, gdrs-tuned-ema-critics1-seed5]
    - [sac-mlp-ema-critics2-mean, sac-mlp-ema-critics1]
    - [gdrs-tuned-critics2-mean, sac-mlp-ema-critics2-mean]
    - [gdrs-tuned-critics4-mean-seed10, gdrs-tuned-critics2-mean-seed10]
    - [gdrs-tuned-critics4-mean-seed10, gdrs-tuned-ema-critics1-seed10]
    - [gdrs-tuned-critics4-mean, gdrs-tuned-critics2-mean]
results_dir: results/learning/${path_name:profile.name,${profile.name}}
hydra:
  sweep:
    dir: ${abspath:${results_dir}}
    subdir: ${path_name:method.name,${method.name}}
