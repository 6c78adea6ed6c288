# GC-Opt-Liss-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
name: GC-Opt-Liss-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 49.47569182865297
  kp_z: 34.62813530371775
  kv_xy: 19.41175960607464
  kv_z: 19.84960510003889
  kR_xy: 940.8817631387291
  kR_z: 10.602467990888526
  kw_xy: 48.91642410933318
  kw_z: 3.980749724018295
  ki_xy: 27.338073515122538
  ki_z: 13.848511479001035
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-PID-aerial_manipulator-s0-n64.db
  trial: 224
  objective: 10.719046963673057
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics
    simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
  commit: 7e76e7ea0990a9699fb9463750dc140ae3245703-dirty
  date: '2026-12-14T18:14:28Z'
  wall_time_s: 196.2
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics simple
    --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics simple
    --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
