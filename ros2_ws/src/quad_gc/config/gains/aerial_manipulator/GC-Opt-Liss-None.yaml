# GC-Opt-Liss-None: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
name: GC-Opt-Liss-None
vehicle: aerial_manipulator
mode: none
gains:
  kp_xy: 19.762912535434808
  kp_z: 26.196982746666585
  kv_xy: 11.350240863501853
  kv_z: 11.702494504434211
  kR_xy: 803.7067034034238
  kR_z: 6.421801173603836
  kw_xy: 44.6944682963991
  kw_z: 3.2897908685274797
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: none
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-None-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-None-aerial_manipulator-s0-n64.db
  trial: 49
  objective: 8.941976921040926
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 50
  episodes: 64
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics
    simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
  commit: e40fefae2aa507f360076973389f3cb63b535ebe
  date: '2026-12-14T17:18:29Z'
  wall_time_s: 247.5
