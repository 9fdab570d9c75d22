#!/usr/bin/env bash
# Copy a finished run directory (a row of the study, a population or a single run) into the repository as the
# committed runs are kept: config.yaml, eval.json, experiment.json, policy.pt and curves.csv gzipped without a
# timestamp; no checkpoints, logs, Hydra records or trajectories.
#   bash scripts/archive_run.sh <run dir> <destination dir>
set -euo pipefail
src=$1 dst=$2
mkdir -p "$dst"
(cd "$src" && find . -name .hydra -prune -o \( -name config.yaml -o -name eval.json -o -name experiment.json \
    -o -name curve.csv -o -name policy.pt -o -name curves.csv \) -print) | while read -r file; do
  mkdir -p "$dst/$(dirname "$file")"
  if [ "$(basename "$file")" = curves.csv ]; then
    gzip -n -c "$src/$file" > "$dst/$file.gz"
  else
    cp "$src/$file" "$dst/$file"
  fi
done
