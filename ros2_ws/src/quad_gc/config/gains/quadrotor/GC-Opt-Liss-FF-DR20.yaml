# GC-Opt-Liss-FF-DR20: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.2 --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR20 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
name: GC-Opt-Liss-FF-DR20
vehicle: quadrotor
mode: ff
ff_derivatives: full
gains:
  kp_xy: 24.28679931611103
  kp_z: 34.195235234977545
  kv_xy: 6.864846973937343
  kv_z: 14.793160976683373
  kR_xy: 540.4749555280274
  kR_z: 7.523063049021533
  kw_xy: 18.63496219598512
  kw_z: 4.5105934036793185
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.2
  mode: ff
  ff_derivatives: full
  optimisation: Opt (Optuna TPE)
  search_ranges:
    kp_xy:
    - 0.0
    - 50.0
    kp_z:
    - 0.0
    - 50.0
    kv_xy:
    - 0.0
    - 20.0
    kv_z:
    - 0.0
    - 20.0
    kR_xy:
    - 0.0
    - 1000.0
    kR_z:
    - 0.0
    - 20.0
    kw_xy:
    - 0.0
    - 200.0
    kw_z:
    - 0.0
    - 10.0
  study: GC-Opt-Liss-FF-DR20-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR20-quadrotor-s0-n256.db
  trial: 167
  objective: 13.187809066357532
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 242
  best_tune_objective: 13.23322049059933
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    242: 13.174675
    243: 13.164167
    229: 13.179598
    167: 13.191452
    237: 13.1237
  val_reward: 13.191452
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.2 --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR20 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  commit: 11428f4602eb8021dae635415a6e5b7f383fcdf1
  date: '2026-12-15T22:01:30Z'
  wall_time_s: 1.0
  tuning_wall_time_s: 180.4
  command_history:
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.2 --trials 250 --episodes
    256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR20 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  - python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.2 --trials 250 --episodes
    256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR20 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR20.yaml
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 13.045339710517583
    reward_std: 2.437747922130581
    reward_median: 13.700167172990739
    reward_iqr:
    - 13.077414058890193
    - 14.061756725996732
    pos_rmse_mean: 0.13343968846665769
    pos_rmse_std: 0.23238752007235053
    pos_rmse_median: 0.09333428361655313
    pos_rmse_iqr:
    - 0.07423712794444448
    - 0.11332350808153997
    yaw_rmse_mean: 0.4055637530836267
    yaw_rmse_std: 0.2839691874162814
    yaw_rmse_median: 0.3468676628300904
    yaw_rmse_iqr:
    - 0.19658958379330962
    - 0.5470843491222428
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.2
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 13.044306878698753
    reward_std: 2.44304159424254
    reward_median: 13.700193420964949
    reward_iqr:
    - 13.07748407142922
    - 14.061008705252899
    pos_rmse_mean: 0.13281970987811537
    pos_rmse_std: 0.22120561871619293
    pos_rmse_median: 0.09333466207994759
    pos_rmse_iqr:
    - 0.07424680740368254
    - 0.11332356470978137
    yaw_rmse_mean: 0.4059647654842964
    yaw_rmse_std: 0.28532105683065057
    yaw_rmse_median: 0.3467020147316151
    yaw_rmse_iqr:
    - 0.19659001658489053
    - 0.5471901604626618
    vehicle: quadrotor
    task: lissajous
    dynamics: simple
    dr_level: 0.2
    purpose: eval
    seed: 0
    steps: 500
    point: com
    delta_p: 0.1
    kernel: squared
    dtype: float64
  eval_commit: e7dc9557d6054f2cf5124832712be681130099f3
