#!/usr/bin/env bash
# The agents and reference policies on the default scenario, 3 seeds, EPISODES training episodes each;
# prints one JSON line per run (eval.json / metrics.json) into runs/compare/results.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
EPISODES=${EPISODES:-50}
OUT=runs/compare
mkdir -p "$OUT"
: > "$OUT/results.jsonl"
PY=.venv/bin/python
common=(episodes="$EPISODES" eval.episodes=8 eval.every_episodes=1000 checkpoint.every_episodes=1000 logger.mode=disabled)
for seed in 0 1 2; do
  for agent in gdrs sac-mlp dqnrs ppors; do
    dir="$OUT/$agent-$seed"
    case $agent in
      gdrs) $PY recipes/gdrs.py "${common[@]}" seed=$seed hydra.run.dir="$dir" > "$dir.log" 2>&1 ;;
      sac-mlp) $PY recipes/gdrs.py actor=mlp "${common[@]}" seed=$seed hydra.run.dir="$dir" > "$dir.log" 2>&1 ;;
      dqnrs) $PY recipes/dqn.py "${common[@]}" seed=$seed hydra.run.dir="$dir" > "$dir.log" 2>&1 ;;
      ppors) $PY recipes/ppo.py "${common[@]}" seed=$seed hydra.run.dir="$dir" > "$dir.log" 2>&1 ;;
    esac
    $PY -c "import json,sys; d=json.load(open('$dir/eval.json')); d['seed']=$seed; print(json.dumps(d))" >> "$OUT/results.jsonl"
  done
  for policy in random hover; do
    dir="$OUT/$policy-$seed"
    $PY recipes/evaluate.py policy=$policy seed=$seed episodes=8 hydra.run.dir="$dir" > "$dir.log" 2>&1
    $PY -c "import json; d=json.load(open('$dir/metrics.json')); print(json.dumps({'agent': d['policy'], 'seed': $seed, **d['metrics']}))" >> "$OUT/results.jsonl"
  done
done
.venv/bin/python scripts/summarize_compare.py "$OUT/results.jsonl" | tee "$OUT/summary.md"
