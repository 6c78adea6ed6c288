# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics simple --dr 0 --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 28.12751592032388
  kp_z: 24.45861490867625
  kv_xy: 10.904866978590261
  kv_z: 9.4965561427448
  kR_xy: 881.8044810488234
  kR_z: 4.090041376593517
  kw_xy: 42.37951713490442
  kw_z: 2.292534154350098
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-aerial_manipulator-s0-n128
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-aerial_manipulator-s0-n128.db
  trial: 112
  objective: 12.896843512083098
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 120
  episodes: 128
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics
    simple --dr 0 --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
  commit: 9d91a046afd40d598ee8ae1d68d719343b09296b-dirty
  date: '2026-12-14T17:42:44Z'
  wall_time_s: 113.0
