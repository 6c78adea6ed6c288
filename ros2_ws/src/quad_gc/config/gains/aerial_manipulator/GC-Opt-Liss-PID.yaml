# GC-Opt-Liss-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
name: GC-Opt-Liss-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 45.0545073002521
  kp_z: 23.118027360421145
  kv_xy: 18.311710211816376
  kv_z: 19.091413753241387
  kR_xy: 940.8619784159039
  kR_z: 9.041173458468808
  kw_xy: 47.234723604188545
  kw_z: 6.010335172447802
  ki_xy: 25.932891204092893
  ki_z: 14.580760759826347
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-PID-aerial_manipulator-s0-n64.db
  trial: 128
  objective: 10.48954572420077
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics
    simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
  commit: 11bcf3227225e7a1c21a40e809dd49904d4ed2be-dirty
  date: '2026-12-14T17:34:02Z'
  wall_time_s: 260.9
