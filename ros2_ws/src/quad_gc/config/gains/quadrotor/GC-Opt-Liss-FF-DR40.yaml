# GC-Opt-Liss-FF-DR40: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple --dr 0.4 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
name: GC-Opt-Liss-FF-DR40
vehicle: quadrotor
mode: ff
gains:
  kp_xy: 21.58832749448581
  kp_z: 28.991781035511185
  kv_xy: 9.16339436599799
  kv_z: 11.617689780837994
  kR_xy: 832.2655689990762
  kR_z: 6.014739116013617
  kw_xy: 57.992344450449934
  kw_z: 3.7537194554399274
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.4
  mode: ff
  optimisation: Opt (Optuna TPE)
  study: GC-Opt-Liss-FF-DR40-quadrotor-s0-n64
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR40-quadrotor-s0-n64.db
  trial: 146
  objective: 11.573471339326558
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
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics simple
    --dr 0.4 --trials 150 --episodes 64 --seed 0 --batch 10 --fail-stale --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
  commit: 5196542872db341887af91550edb46881bee7d50-dirty
  date: '2026-12-14T17:32:11Z'
  wall_time_s: 204.4
