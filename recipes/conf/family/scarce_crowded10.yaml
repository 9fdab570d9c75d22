# @package _global_
# Benchmark family scarce_crowded10: B = 0.1 MHz, f_u = 100 kcycles/s and K = 10 together.
# With figure=study, each row trains per layout on the family's first held-out layouts (member i: env seed
# 5000 + i) and writes to results/benchmark/learning/<family>/<row>/. The scenario must equal
# rsma_torchrl.benchmark.FAMILIES[name]'s (tests/test_benchmark.py); a family never changes meaning.
family:
  name: scarce_crowded10
env:
  num_gts: 10
  bandwidth_hz: 1.0e5
  f_uav: 100.0
env_seed: 5000         # the family's held-out layouts (rsma_torchrl.benchmark.HELD_OUT_SEEDS) from the first
results_dir: results/benchmark/learning/${family.name}
