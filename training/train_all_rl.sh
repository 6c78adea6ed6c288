#!/usr/bin/env bash
# Train every shipped RL policy of the experiments with the chosen CPU recipe, one run after
# another, and export each into the quad_rl package with its commands, commit, training wall
# time, env-steps, 'val' curve (val.jsonl in the run dir) and held-out metrics on 1000 'eval'
# episodes (reported, never used to choose: the exported checkpoint is the best on 'val').
#
#   flock .git/heavy.lock training/train_all_rl.sh [NAME_vehicle ...]   # all, or only the named
#   TRAIN_ARGS="--time-budget-min 30" flock .git/heavy.lock training/train_all_rl.sh NAME_vehicle
#
# TRAIN_ARGS: extra options of training/train_rl.py for every run (recorded in each policy's
# metadata command), e.g. twice the recipe's 15-minute budget.
#
# Resumable: a run whose directory holds checkpoints but no policy.pt continues from its newest
# checkpoint (training time already spent counts against the budget); a finished run is skipped.
# Run it on an otherwise idle machine (DEVELOPERS.md: heavy work one at a time).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source env.sh >/dev/null
POLICIES=ros2_ws/src/quad_rl/config/policies
SCHEDULE=${SCHEDULE:-cpu}
SEED=${SEED:-0}
read -r -a EXTRA <<< "${TRAIN_ARGS:-}"

MODELS=(
  RL-Opt-Liss-FF_quadrotor
  RL-Opt-Liss-FF_aerial_manipulator
  RL-Opt-Hover-FF_aerial_manipulator
  RL-Opt-Liss-None_aerial_manipulator
  RL-Opt-Hover-None-EE_aerial_manipulator
  RL-Opt-Hover-None-COM_aerial_manipulator
  RL-Opt-Liss-FF-DR20_quadrotor
  RL-Opt-Liss-FF-DR40_quadrotor
  RL-Opt-Liss-FF-Realistic_quadrotor
)

for model in "${MODELS[@]}"; do
  if [ "$#" -gt 0 ] && ! printf '%s\n' "$@" | grep -qx -- "$model"; then
    continue
  fi
  name=${model%%_*}
  vehicle=${model#*_}
  run_dir="runs/rl/$model-$SCHEDULE-s$SEED"
  if [ -f "$run_dir/policy.pt" ]; then
    echo "=== $model: $run_dir/policy.pt exists, skipped (delete it to retrain)"
    continue
  fi
  resume=()
  latest=$(ls "$run_dir"/model_*.pt 2>/dev/null | sed 's/.*model_\([0-9]*\)\.pt/\1 &/' \
           | sort -n | tail -1 | cut -d' ' -f2 || true)
  [ -n "$latest" ] && resume=(--resume "$latest")
  echo "=== $model ($(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)) ${resume[*]}"
  python training/train_rl.py --config "$model" --schedule "$SCHEDULE" --seed "$SEED" \
    --threads 2 --export "$POLICIES/$vehicle/$name.pt" "${EXTRA[@]}" "${resume[@]}"
done
