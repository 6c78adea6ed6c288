# GC-Opt-Liss-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
name: GC-Opt-Liss-PID
vehicle: aerial_manipulator
mode: pid
gains:
  kp_xy: 40.770019662735095
  kp_z: 25.334100078509834
  kv_xy: 19.882885105462158
  kv_z: 17.86528470894051
  kR_xy: 902.392906972911
  kR_z: 4.3378661832614975
  kw_xy: 63.549997349024636
  kw_z: 3.8925778784237073
  ki_xy: 22.445562665805767
  ki_z: 20.26119700611006
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-PID-aerial_manipulator-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-PID-aerial_manipulator-s0-n64.db
  trial: 47
  objective: 9.871001975696956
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
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --dynamics
    simple --dr 0 --trials 50 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
  commit: e40fefae2aa507f360076973389f3cb63b535ebe
  date: '2026-12-14T17:20:52Z'
  wall_time_s: 137.5
