#!/usr/bin/env bash
# The regime map (figure=regime_map, profile=map): one multirun per axis of recipes/conf/grid/regime_map/, each
# into runs/experiments/regime_map/<axis>/; after each, results/benchmark/regime_map.* is rewritten from every
# axis run so far. Extra arguments go to every multirun (a launcher, threads=1, ...).
#   bash scripts/run_regime_map.sh hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
#   AXES="f_gt p_max" bash scripts/run_regime_map.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
AXES=${AXES:-"f_gt p_max num_slots bandwidth f_uav r_min task_data task_cycles area num_gts split corners"}
for axis in $AXES; do
  start=$(date +%s)
  $PY recipes/experiments.py figure=regime_map profile=map grid=regime_map/"$axis" "$@"
  echo "[regime_map] $axis: $(( $(date +%s) - start )) s"
done
