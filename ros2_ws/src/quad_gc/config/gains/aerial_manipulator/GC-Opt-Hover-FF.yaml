# GC-Opt-Hover-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
name: GC-Opt-Hover-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 20.15178307927454
  kp_z: 24.002030509635944
  kv_xy: 6.920171322598648
  kv_z: 8.08885059664532
  kR_xy: 792.4041052669571
  kR_z: 8.725939007840822
  kw_xy: 44.41094261977081
  kw_z: 6.224932803026082
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-FF-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-FF-aerial_manipulator-s0-n64.db
  trial: 138
  objective: 13.346930333895086
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 150
  episodes: 64
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple
    --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
  commit: 6b1eb040a21557643885672c450c7e540bb17d88-dirty
  date: '2026-12-14T17:37:47Z'
  wall_time_s: 212.5
