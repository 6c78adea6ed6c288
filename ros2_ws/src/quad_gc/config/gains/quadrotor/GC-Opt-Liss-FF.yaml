# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0 --trials 250 --episodes 256 --seed 0 --batch 10 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 32.04502827565343
  kp_z: 22.18277123733367
  kv_xy: 12.661483364354742
  kv_z: 8.847253845111293
  kR_xy: 995.070055127052
  kR_z: 4.535015422536294
  kw_xy: 43.05491160187628
  kw_z: 2.832196604656266
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-quadrotor-s0-n256.db
  trial: 248
  objective: 13.372977324069284
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0 --trials 250 --episodes 256 --seed 0 --batch 10 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF.yaml
  commit: 1451c594f46cb18cd5cbb3e85731112a33040a92-dirty
  date: '2026-12-14T17:00:03Z'
  wall_time_s: 1032.4
