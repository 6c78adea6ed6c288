# GC-Opt-Hover-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
name: GC-Opt-Hover-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 20.5914854264853
  kp_z: 24.704275728545394
  kv_xy: 6.5626037069497185
  kv_z: 8.964019175848136
  kR_xy: 894.4228066811743
  kR_z: 10.174444042493887
  kw_xy: 30.725736479443697
  kw_z: 6.889849969009298
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Hover-FF-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Hover-FF-aerial_manipulator-s0-n64.db
  trial: 241
  objective: 13.412361056288065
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple
    --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
  commit: c16e0fe7b048cca46aa44e559ee3e9491af418e5-dirty
  date: '2026-12-14T18:18:11Z'
  wall_time_s: 252.9
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple --dr
    0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode ff --dynamics simple --dr
    0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-FF.yaml
