# GC-Opt-Hover-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
name: GC-Opt-Hover-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 17.300263460737916
  kp_z: 27.06037800566584
  kv_xy: 4.906405917750504
  kv_z: 12.200325589663162
  kR_xy: 871.0378180306067
  kR_z: 6.721752294004555
  kw_xy: 30.361575641296966
  kw_z: 6.263697755025642
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-FF-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-FF-aerial_manipulator-s0-n64.db
  trial: 33
  objective: 13.146520756916493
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple
    --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
  commit: e1a3705521400d4cb1790b0108ee6ac320c84bb2-dirty
  date: '2026-12-14T17:24:35Z'
  wall_time_s: 213.5
