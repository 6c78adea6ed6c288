# GC-Opt-Liss-None: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
name: GC-Opt-Liss-None
vehicle: aerial_manipulator
mode: none
gains:
  kp_xy: 30.261572246987086
  kp_z: 21.151823613978372
  kv_xy: 15.737018650837836
  kv_z: 16.36542861676604
  kR_xy: 882.6360768895565
  kR_z: 5.7398681382973
  kw_xy: 51.192019936748885
  kw_z: 4.067597260222854
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: none
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-None-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-None-aerial_manipulator-s0-n64.db
  trial: 147
  objective: 9.985124108887439
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 150
  episodes: 64
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --dynamics
    simple --dr 0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
  commit: 39046a6770ff89a6e7a3087c7ed9f72c515e621b-dirty
  date: '2026-12-14T17:29:35Z'
  wall_time_s: 176.4
