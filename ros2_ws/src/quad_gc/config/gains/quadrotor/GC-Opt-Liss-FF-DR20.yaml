# GC-Opt-Liss-FF-DR20: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.2 --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
name: GC-Opt-Liss-FF-DR20
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 23.2653970245791
  kp_z: 28.016487749803826
  kv_xy: 11.564940680885066
  kv_z: 10.670913864867849
  kR_xy: 929.1346932945737
  kR_z: 5.448597413795438
  kw_xy: 44.76246689271667
  kw_z: 3.6844005204120043
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.2
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-DR20-quadrotor-s0-n128
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR20-quadrotor-s0-n128.db
  trial: 243
  objective: 12.859768844088642
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 250
  episodes: 128
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0.2 --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  commit: 92639e6a1c7db0ea28e9b3bd4cd0ee3570357fb5-dirty
  date: '2026-12-14T18:10:40Z'
  wall_time_s: 290.5
  command_history:
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.2
    --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.2
    --trials 250 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
