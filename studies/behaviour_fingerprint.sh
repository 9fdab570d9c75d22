#!/usr/bin/env bash
# Short runs of every agent and of the SAC loss's critic and temperature variants, one line each with the final
# evaluation, so that a refactor of the agents can be checked bit for bit on one machine:
#   bash studies/behaviour_fingerprint.sh > before.txt   (then again after the change, and diff the two)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
OUT=$(mktemp -d)
COMMON="episodes=3 env.num_slots=10 eval.every_episodes=2 eval.episodes=2 checkpoint.every_episodes=100 replay.batch_size=16 logger.mode=disabled eval.optimality=false"
run() {  # name recipe overrides...
  local name=$1 recipe=$2
  shift 2
  OMP_NUM_THREADS=1 $PY recipes/"$recipe" hydra.run.dir="$OUT/$name" $COMMON "$@" > "$OUT/$name.log" 2>&1 \
    || { echo "$name FAILED"; tail -5 "$OUT/$name.log"; return; }
  echo "$name $($PY studies/fingerprint_run.py "$OUT/$name")"
}
run gdrs-paper gdrs.py actor.denoising_steps=3
run gdrs-tuned gdrs.py agent=gdrs_tuned eval.mode_draws=4
run sac-mlp gdrs.py actor=mlp
run sac-mlp-pairs-learned-alpha gdrs.py actor=mlp loss.critic_pairs=flight loss.learn_alpha=true
run gdrs-population-learned-alpha gdrs.py actor.denoising_steps=3 population=2 loss.learn_alpha=true
run sac-mlp-population-pairs-mean gdrs.py actor=mlp population=2 loss.learn_alpha=true loss.critic_pairs=flight loss.critic_combine=mean
run ppors ppo.py loss.steps_per_batch=10 loss.minibatch_size=5
run dqnrs dqn.py
rm -rf "$OUT"
