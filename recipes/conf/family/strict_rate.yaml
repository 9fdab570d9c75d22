# @package _global_
# Benchmark family strict_rate: a strict minimum rate r_min = 1.0 (constraint C10) in the default scenario.
# With figure=study, each row trains per layout on the family's first held-out layouts (member i: env seed
# 5000 + i) and writes to results/benchmark/learning/<family>/<row>/. The scenario must equal
# rsma_torchrl.benchmark.FAMILIES[name]'s (tests/test_benchmark.py); a family never changes meaning.
family:
  name: strict_rate
env:
  r_min: 1.0
env_seed: 5000         # the family's held-out layouts (rsma_torchrl.benchmark.HELD_OUT_SEEDS) from the first
results_dir: results/benchmark/learning/${family.name}
