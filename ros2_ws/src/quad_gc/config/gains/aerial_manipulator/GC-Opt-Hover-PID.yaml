# GC-Opt-Hover-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
name: GC-Opt-Hover-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 40.040969065638635
  kp_z: 38.62077253331646
  kv_xy: 10.80111481955792
  kv_z: 14.824232399877381
  kR_xy: 946.6329885667024
  kR_z: 5.980220336155265
  kw_xy: 33.06370351129894
  kw_z: 4.558882780244891
  ki_xy: 2.167201665405586
  ki_z: 21.316226457391956
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-PID-aerial_manipulator-s0-n64.db
  trial: 128
  objective: 13.020127042364795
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics
    simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  commit: 6b1eb040a21557643885672c450c7e540bb17d88-dirty
  date: '2026-12-14T17:36:47Z'
  wall_time_s: 266.2
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple
    --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple
    --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
