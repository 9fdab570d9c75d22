#!/usr/bin/env bash
# Run every figure of the paper (docs/system_model.md section 8) in one profile, one Hydra multirun per figure, and record
# each figure's wall time; extra arguments go to every run (a launcher, threads=1, ...). Then check the claims.
#   bash scripts/run_quick_figures.sh                                              # quick, sequential
#   bash scripts/run_quick_figures.sh hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
#   PROFILE=paper bash scripts/run_quick_figures.sh hydra/launcher=ray
#   OUT=results/quick_single bash scripts/run_quick_figures.sh population=1 seed=0,1,2   # one job per seed
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
PROFILE=${PROFILE:-quick}
OUT=${OUT:-results/$PROFILE}
FIGURES=${FIGURES:-"fig3_methods fig4_lr fig5_denoising fig6_power fig7_subslots fig8_task fig9_fu_b fig10_trajectories"}
mkdir -p "$OUT"
times="$OUT/wall_times.csv"
[ -f "$times" ] || echo "figure,wall_s,arguments" > "$times"
for figure in $FIGURES; do
  start=$(date +%s)
  $PY recipes/experiments.py figure="$figure" profile="$PROFILE" results_dir="$OUT" "$@"
  echo "$figure,$(( $(date +%s) - start )),$*" >> "$times"
done
$PY recipes/aggregate.py --claims "$OUT"
