#!/usr/bin/env bash
# Tune every shipped GC-Opt gain set, one study after another (SPEC.md: Optuna TPE, 250 trials,
# 256 tuning episodes, 500-step rollouts), and write each into the quad_gc package with its
# command, commit, wall time, 'val' choice and held-out metrics on 1000 'eval' episodes.
#
#   flock .git/heavy.lock training/tune_all.sh [NAME ...]    # all sets, or only the named ones
#
# Resumable: a study lives in runs/tuning/<study>.db, so a rerun continues an interrupted study
# and only re-scores (val, eval) a finished one. Run it on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source env.sh >/dev/null
export TQDM_MININTERVAL=${TQDM_MININTERVAL:-20}
GAINS=ros2_ws/src/quad_gc/config/gains

# name | vehicle | options
STUDIES=(
  "GC-Opt-Liss-FF|quadrotor|--task lissajous --mode ff"
  "GC-Opt-Liss-FF-DR20|quadrotor|--task lissajous --mode ff --dr 0.2"
  "GC-Opt-Liss-FF-DR40|quadrotor|--task lissajous --mode ff --dr 0.4"
  "GC-Opt-Liss-FF-Realistic|quadrotor|--task lissajous --mode ff --dynamics realistic"
  "GC-Opt-Liss-FF|aerial_manipulator|--task lissajous --mode ff"
  "GC-Opt-Liss-None|aerial_manipulator|--task lissajous --mode none"
  "GC-Opt-Liss-PID|aerial_manipulator|--task lissajous --mode pid"
  "GC-Opt-Liss-PID-Authors|aerial_manipulator|--task lissajous --mode pid --pid-style authors"
  "GC-Opt-Hover-FF|aerial_manipulator|--task hover --mode ff"
  "GC-Opt-Hover-None|aerial_manipulator|--task hover --mode none"
  "GC-Opt-Hover-PID|aerial_manipulator|--task hover --mode pid"
  "GC-Opt-Hover-PID-Authors|aerial_manipulator|--task hover --mode pid --pid-style authors"
  "GC-Opt-Liss-FF-WideRange|quadrotor|--task lissajous --mode ff --range-scale 2"
)

for entry in "${STUDIES[@]}"; do
  IFS='|' read -r name vehicle options <<<"$entry"
  if [ "$#" -gt 0 ] && ! printf '%s\n' "$@" | grep -qx -- "$name\|$vehicle/$name"; then
    continue
  fi
  echo "=== $vehicle/$name ($(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg))"
  # shellcheck disable=SC2086
  python -m training.tune_gc --vehicle "$vehicle" $options --trials 250 --episodes 256 \
    --seed 0 --batch 10 --threads 1 --name "$name" \
    --out "$GAINS/$vehicle/$name.yaml"
done
