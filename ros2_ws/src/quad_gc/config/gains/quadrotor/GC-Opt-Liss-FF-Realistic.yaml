# GC-Opt-Liss-FF-Realistic: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
name: GC-Opt-Liss-FF-Realistic
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 4.515044930864311
  kp_z: 5.433912006120793
  kv_xy: 3.125228584391733
  kv_z: 2.2656915394650134
  kR_xy: 654.6638173227914
  kR_z: 11.452081098608886
  kw_xy: 62.615700867825204
  kw_z: 8.506958729937534
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: realistic
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-Realistic-quadrotor-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-Realistic-quadrotor-s0-n64.db
  trial: 95
  objective: 9.098055905438786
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
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic
    --dr 0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
  commit: 06f759a85f17280ae26f6d1fdd9a047e32e20f78-dirty
  date: '2026-12-14T18:02:28Z'
  wall_time_s: 415.3
  command_history:
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic --dr
    0 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic --dr
    0 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
