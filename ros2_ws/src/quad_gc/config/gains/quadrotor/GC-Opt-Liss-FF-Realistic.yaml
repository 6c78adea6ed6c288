# GC-Opt-Liss-FF-Realistic: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-Realistic --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
name: GC-Opt-Liss-FF-Realistic
vehicle: quadrotor
mode: ff
ff_derivatives: full
gains:
  kp_xy: 18.796461544861543
  kp_z: 34.70657141205346
  kv_xy: 5.858907814253013
  kv_z: 16.345691807195635
  kR_xy: 572.4415094229785
  kR_z: 13.469302889418861
  kw_xy: 59.121660627761415
  kw_z: 6.093032344179069
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: realistic
  dr: 0.0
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
  study: GC-Opt-Liss-FF-Realistic-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-Realistic-quadrotor-s0-n256.db
  trial: 152
  objective: 12.977948033510994
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 246
  best_tune_objective: 13.005843409217746
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    246: 13.000206
    194: 13.009245
    152: 13.014481
    224: 12.978916
    173: 12.974113
  val_reward: 13.014481
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dynamics realistic
    --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-Realistic --out
    ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-Realistic.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:23:40Z'
  wall_time_s: 201.9
  tuning_wall_time_s: 201.9
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 12.911381754780434
    reward_std: 2.7669389577629064
    reward_median: 13.707426878377795
    reward_iqr:
    - 12.963581347162837
    - 14.128386242154985
    pos_rmse_mean: 0.1511868405573198
    pos_rmse_std: 0.2662601823159695
    pos_rmse_median: 0.09798715211702316
    pos_rmse_iqr:
    - 0.075242126269126
    - 0.12182839525667451
    yaw_rmse_mean: 0.4675008958052439
    yaw_rmse_std: 0.3373795043034794
    yaw_rmse_median: 0.39459150994098924
    yaw_rmse_iqr:
    - 0.20565426820771238
    - 0.6447059671730891
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: realistic
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 12.911497224780064
    reward_std: 2.766646592546401
    reward_median: 13.707579701993456
    reward_iqr:
    - 12.963483026601864
    - 14.128404087858636
    pos_rmse_mean: 0.14819582847286428
    pos_rmse_std: 0.24653783105647986
    pos_rmse_median: 0.0979889267376913
    pos_rmse_iqr:
    - 0.07528267431213247
    - 0.12176810267054736
    yaw_rmse_mean: 0.4691859837421763
    yaw_rmse_std: 0.3430511027277073
    yaw_rmse_median: 0.39350392618203933
    yaw_rmse_iqr:
    - 0.20596012939733815
    - 0.6441745551261331
    vehicle: quadrotor
    task: lissajous
    dynamics: realistic
    dr_level: 0.0
    purpose: eval
    seed: 0
    steps: 500
    point: com
    delta_p: 0.1
    kernel: squared
    dtype: float64
  eval_commit: e7dc9557d6054f2cf5124832712be681130099f3
