# GC-Opt-Liss-PID-Authors: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --pid-style authors --trials 250 --episodes 256 --seed 0 --workers 2 --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID-Authors.yaml
name: GC-Opt-Liss-PID-Authors
vehicle: aerial_manipulator
mode: pid
ff_derivatives: full
pid_style: authors
gains:
  kp_xy: 46.400139092831665
  kp_z: 43.70534133886824
  kv_xy: 13.817562888762101
  kv_z: 18.252191875444545
  kR_xy: 498.94497011332265
  kR_z: 18.80117689754873
  kw_xy: 27.68399534951477
  kw_z: 9.227041451856953
  ki_xy: 42.50087171499874
  ki_z: 18.118152153301246
  ki_R_xy: 649.9456633195714
  ki_R_z: 2.453821495761749
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
  ff_derivatives: full
  pid_style: authors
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
    ki_xy:
    - 0.0
    - 50.0
    ki_z:
    - 0.0
    - 50.0
    ki_R_xy:
    - 0.0
    - 1000.0
    ki_R_z:
    - 0.0
    - 20.0
  study: GC-Opt-Liss-PID-Authors-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-PID-Authors-aerial_manipulator-s0-n256.db
  trial: 148
  objective: 9.625838818054905
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 241
  best_tune_objective: 9.728989518135052
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    241: 9.438822
    190: 9.391068
    226: 9.338348
    148: 9.655163
    248: 9.239954
  val_reward: 9.655163
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --pid-style
    authors --trials 250 --episodes 256 --seed 0 --workers 2 --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID-Authors.yaml
  commit: 5b6842536addd61045ce629eda6a00dc073ee826-dirty
  date: '2026-12-19T00:13:40Z'
  wall_time_s: 132.2
  tuning_wall_time_s: 132.2
  eval:
    episodes: 1000
    failures: 4
    reward_mean: 9.229849121672867
    reward_std: 5.721278191945109
    reward_median: 10.777049202799798
    reward_iqr:
    - 6.889173189630732
    - 12.881230928353965
    pos_rmse_mean: 0.25992520620203036
    pos_rmse_std: 0.3295266271126551
    pos_rmse_median: 0.17574792612659002
    pos_rmse_iqr:
    - 0.11934589128965026
    - 0.26805471225221716
    yaw_rmse_mean: 0.49622239395776285
    yaw_rmse_std: 0.33406927445708134
    yaw_rmse_median: 0.4177590407194116
    yaw_rmse_iqr:
    - 0.24003058186551493
    - 0.675605114748668
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 4
    reward_mean: 9.229573046641509
    reward_std: 5.7204549318567635
    reward_median: 10.77694736693943
    reward_iqr:
    - 6.903424784978178
    - 12.881232393267943
    pos_rmse_mean: 0.2595542411902174
    pos_rmse_std: 0.32393909056292886
    pos_rmse_median: 0.1757479428853198
    pos_rmse_iqr:
    - 0.11934584831640305
    - 0.2685254107933338
    yaw_rmse_mean: 0.49705726237564885
    yaw_rmse_std: 0.33547077834281386
    yaw_rmse_median: 0.4177603659949293
    yaw_rmse_iqr:
    - 0.24003057090824892
    - 0.6766971684016727
    vehicle: aerial_manipulator
    task: lissajous
    dynamics: simple
    dr_level: 0.0
    purpose: eval
    seed: 0
    steps: 500
    point: ee
    delta_p: 0.1
    kernel: squared
    dtype: float64
  eval_commit: e7dc9557d6054f2cf5124832712be681130099f3
