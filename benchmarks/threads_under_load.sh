#!/usr/bin/env bash
# Wall time of three training jobs at threads=1 (the default) and threads=null (torch's default, one per core),
# alone and beside one busy process (a Python spin loop on a core), one job at a time:
#   SMOKE  the README's one-minute run;  GDRS  recipes/gdrs.py, 20 episodes;  PPO  loss=ppo, 20 episodes
# (eval.optimality=false for the last two: no DP solve in the time). The ratio threads=null / threads=1 of each
# pair, measured in the same run, is the figure; docs/benchmarks.md has the last one.
#   bash benchmarks/threads_under_load.sh
set -euo pipefail
cd "$(dirname "$0")/.."
P=.venv/bin/python
OUT=$(mktemp -d)
SMOKE="episodes=30 env.num_slots=20 env.num_gts=2 env.area_x=200 env.area_y=200 actor.denoising_steps=5 eval.every_episodes=10 logger.mode=disabled"
GDRS="episodes=20 eval.optimality=false logger.mode=disabled"
PPO="loss=ppo actor=mlp episodes=20 eval.optimality=false logger.mode=disabled"
wall() {  # threads args... -> seconds
  local threads=$1; shift
  rm -rf "$OUT/run"
  local t0 t1
  t0=$(date +%s.%N)
  # shellcheck disable=SC2068
  $P recipes/gdrs.py $@ threads="$threads" hydra.run.dir="$OUT/run" > "$OUT/log" 2>&1 || { tail -5 "$OUT/log"; exit 1; }
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}
for load in idle busy1; do
  busy=""
  if [ "$load" = busy1 ]; then python3 -c "while True: pass" & busy=$!; fi
  for job in SMOKE GDRS PPO; do
    one=$(wall 1 ${!job})
    all=$(wall null ${!job})
    printf "%-6s %-6s threads=1 %7.1f s   threads=null %7.1f s   null/1 %.2f\n" "$job" "$load" "$one" "$all" \
      "$(echo "$all / $one" | bc -l)"
  done
  if [ -n "$busy" ]; then kill "$busy"; fi
done
rm -rf "$OUT"
