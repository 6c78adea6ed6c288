# GC-Opt-Hover-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
name: GC-Opt-Hover-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 41.09977237650833
  kp_z: 36.009502558914306
  kv_xy: 11.045301940214017
  kv_z: 13.962066707546121
  kR_xy: 854.9858935759873
  kR_z: 6.217287117061095
  kw_xy: 33.15834430926254
  kw_z: 5.075561968703082
  ki_xy: 0.08883641990572695
  ki_z: 22.332979692175613
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-PID-aerial_manipulator-s0-n64.db
  trial: 241
  objective: 13.200240272347234
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 250
  episodes: 64
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics
    simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  commit: c16e0fe7b048cca46aa44e559ee3e9491af418e5-dirty
  date: '2026-12-14T18:18:54Z'
  wall_time_s: 256.0
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple
    --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple
    --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple
    --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
