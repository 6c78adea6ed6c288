# GC-Opt-Hover-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
name: GC-Opt-Hover-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 49.83706341110642
  kp_z: 34.05912629387149
  kv_xy: 11.12506235535989
  kv_z: 14.2629061167867
  kR_xy: 920.0587324886135
  kR_z: 4.240237006623713
  kw_xy: 38.89652850614687
  kw_z: 4.834488342350768
  ki_xy: 5.323923538941089
  ki_z: 17.963827040924123
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-PID-aerial_manipulator-s0-n64.db
  trial: 34
  objective: 12.604753395088018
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --dynamics
    simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  commit: e1a3705521400d4cb1790b0108ee6ac320c84bb2-dirty
  date: '2026-12-14T17:25:21Z'
  wall_time_s: 191.3
