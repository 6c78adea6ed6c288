# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics simple --dr 0 --trials 60 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: aerial_manipulator
mode: ff
gains:
  kp_xy: 16.304427558169227
  kp_z: 17.29041015466715
  kv_xy: 11.902269835647553
  kv_z: 8.006346029836847
  kR_xy: 989.2622936153573
  kR_z: 3.8610668043363074
  kw_xy: 49.57773542941199
  kw_z: 2.4494793200992375
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-aerial_manipulator-s0-n128
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-aerial_manipulator-s0-n128.db
  trial: 60
  objective: 12.5994918554129
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 60
  episodes: 128
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --dynamics
    simple --dr 0 --trials 60 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
  commit: fd513ba1a6bd14937e42289c968418b685117b1f
  date: '2026-12-14T17:13:58Z'
  wall_time_s: 101.7
