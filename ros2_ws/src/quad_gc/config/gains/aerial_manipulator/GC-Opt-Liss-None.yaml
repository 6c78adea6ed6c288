# GC-Opt-Liss-None: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
name: GC-Opt-Liss-None
vehicle: aerial_manipulator
mode: none
gains:
  kp_xy: 36.19863193258437
  kp_z: 22.506613651235394
  kv_xy: 15.128854270144073
  kv_z: 16.210986143185664
  kR_xy: 979.3829238325555
  kR_z: 6.533890314101006
  kw_xy: 43.50186490386804
  kw_z: 3.744741439108904
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: none
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-None-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-None-aerial_manipulator-s0-n64.db
  trial: 233
  objective: 10.210620471031369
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics
    simple --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
  commit: 2747cdf23c463089db730add0b1ce5463a68bcb2-dirty
  date: '2026-12-14T18:13:52Z'
  wall_time_s: 184.4
  command_history:
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics simple
    --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
  - python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics simple
    --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
