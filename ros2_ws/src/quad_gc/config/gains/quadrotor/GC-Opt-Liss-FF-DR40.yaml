# GC-Opt-Liss-FF-DR40: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.4 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
name: GC-Opt-Liss-FF-DR40
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 22.13584346556494
  kp_z: 30.778577675204808
  kv_xy: 9.996006580272889
  kv_z: 11.532208581501262
  kR_xy: 708.1993134630486
  kR_z: 5.6455628948772505
  kw_xy: 31.676895772808365
  kw_z: 4.339475316262401
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.4
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-DR40-quadrotor-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR40-quadrotor-s0-n64.db
  trial: 247
  objective: 11.793526759662964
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
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0.4 --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
  commit: 2b8e7e6a8e824cafced708263a856dc63a64e89a-dirty
  date: '2026-12-14T18:04:22Z'
  wall_time_s: 109.5
  command_history:
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.4
    --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.4
    --trials 250 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
