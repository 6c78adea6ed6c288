# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics simple --dr 0 --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 31.979842637746525
  kp_z: 25.99260893964012
  kv_xy: 9.988504476416837
  kv_z: 9.31002850157908
  kR_xy: 915.6084811939019
  kR_z: 6.494541383289745
  kw_xy: 42.443297604990505
  kw_z: 3.5297783239774905
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-aerial_manipulator-s0-n128
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-aerial_manipulator-s0-n128.db
  trial: 247
  objective: 13.000886510554453
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 250
  episodes: 128
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics
    simple --dr 0 --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
  commit: 96d1e441cb88d876c72c624dd20e05c658ca8bcb-dirty
  date: '2026-12-14T18:11:03Z'
  wall_time_s: 313.5
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics simple
    --dr 0 --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics simple
    --dr 0 --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
