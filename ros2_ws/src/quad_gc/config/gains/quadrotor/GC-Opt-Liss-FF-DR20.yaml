# GC-Opt-Liss-FF-DR20: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.2 --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
name: GC-Opt-Liss-FF-DR20
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 18.48717178906395
  kp_z: 20.32521297720795
  kv_xy: 8.657397083730222
  kv_z: 9.39564562368792
  kR_xy: 765.8282544422353
  kR_z: 7.150660643865946
  kw_xy: 33.47818752794007
  kw_z: 3.3251330317263053
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.2
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-DR20-quadrotor-s0-n128
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR20-quadrotor-s0-n128.db
  trial: 36
  objective: 12.725844399035466
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  trials_completed: 120
  episodes: 128
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0.2 --trials 120 --episodes 128 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  commit: 6b1eb040a21557643885672c450c7e540bb17d88-dirty
  date: '2026-12-14T17:39:29Z'
  wall_time_s: 156.0
