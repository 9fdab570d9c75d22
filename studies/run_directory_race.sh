#!/usr/bin/env bash
# Issue 39's probe: start two identical tiny trainings into one run directory at once, TRIES times; count the
# tries where exactly one was refused (RunDirectoryBusyError) and the curves.csv rows duplicated.
#   bash studies/run_directory_race.sh [TRIES]
set -u
tries=${1:-10}; root=$(mktemp -d); refused=0; duplicated=0
for i in $(seq "$tries"); do
  dir="$root/$i"; args=(recipes/gdrs.py "hydra.run.dir=$dir" episodes=2 env.num_slots=5 actor.denoising_steps=3
        eval.optimality=false eval.noise_seeds=0 logger.mode=disabled)
  OMP_NUM_THREADS=1 python "${args[@]}" >"$root/$i.a" 2>&1 & a=$!
  OMP_NUM_THREADS=1 python "${args[@]}" >"$root/$i.b" 2>&1 & b=$!
  wait $a; ra=$?; wait $b; rb=$?
  busy=$(grep -l RunDirectoryBusyError "$root/$i.a" "$root/$i.b" | wc -l)
  [ "$busy" = 1 ] && [ $((ra == 0)) != $((rb == 0)) ] && refused=$((refused + 1))
  dups=$(sort "$dir/curves.csv" | uniq -d | wc -l); [ "$dups" -gt 0 ] && duplicated=$((duplicated + 1))
  echo "try $i: rc $ra $rb, refused $busy, duplicated rows $dups"
done
echo "second run refused in $refused of $tries tries; curves.csv with duplicated rows in $duplicated of $tries"
