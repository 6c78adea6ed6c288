# GC-Opt-Liss-FF-DR40: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.4 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
name: GC-Opt-Liss-FF-DR40
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 15.6947206971168
  kp_z: 23.62192526934827
  kv_xy: 9.225346768921717
  kv_z: 10.484711904780145
  kR_xy: 483.6904158807153
  kR_z: 5.818939028484932
  kw_xy: 29.466816477370152
  kw_z: 5.298849150696697
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.4
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-DR40-quadrotor-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR40-quadrotor-s0-n64.db
  trial: 33
  objective: 11.135392929989589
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
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0.4 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
  commit: e40fefae2aa507f360076973389f3cb63b535ebe
  date: '2026-12-14T17:19:34Z'
  wall_time_s: 154.1
