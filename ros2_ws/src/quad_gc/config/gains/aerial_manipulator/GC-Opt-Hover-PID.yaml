# GC-Opt-Hover-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Hover-PID --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
name: GC-Opt-Hover-PID
vehicle: aerial_manipulator
mode: pid
ff_derivatives: full
pid_style: project
gains:
  kp_xy: 32.17279519425668
  kp_z: 28.828888086571546
  kv_xy: 11.254686607030822
  kv_z: 12.978262853074927
  kR_xy: 660.373483907126
  kR_z: 19.05262805475725
  kw_xy: 28.201209329107293
  kw_z: 7.030417508512096
  ki_xy: 26.06889439199627
  ki_z: 26.186433421108966
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: pid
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
    ki_xy:
    - 0.0
    - 50.0
    ki_z:
    - 0.0
    - 50.0
  study: GC-Opt-Hover-PID-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Hover-PID-aerial_manipulator-s0-n256.db
  trial: 226
  objective: 12.724495373032141
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 226
  best_tune_objective: 12.724495373032141
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    226: 12.757414
    207: 12.714834
    240: 12.747671
    223: 12.744344
    91: 12.682384
  val_reward: 12.757414
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --trials 250
    --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Hover-PID --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:41:01Z'
  wall_time_s: 150.4
  tuning_wall_time_s: 150.4
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 12.747799727003825
    reward_std: 0.8356493737068634
    reward_median: 12.955693012351169
    reward_iqr:
    - 12.534607034694403
    - 13.218554225107656
    pos_rmse_mean: 0.34958046353075556
    pos_rmse_std: 0.11419890146593285
    pos_rmse_median: 0.34803280021121025
    pos_rmse_iqr:
    - 0.2750804305817218
    - 0.42364701167809615
    yaw_rmse_mean: 0.38766784209292426
    yaw_rmse_std: 0.23878303425540787
    yaw_rmse_median: 0.34404882948480986
    yaw_rmse_iqr:
    - 0.21245232302521178
    - 0.5067325919658593
    purpose: eval
    seed: 0
    task: hover
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.747800895512002
    reward_std: 0.8356532041881677
    reward_median: 12.955696398540063
    reward_iqr:
    - 12.5346072033858
    - 13.218555513649001
    pos_rmse_mean: 0.34958047867558195
    pos_rmse_std: 0.11419891022038561
    pos_rmse_median: 0.34803283075859803
    pos_rmse_iqr:
    - 0.27508040026290215
    - 0.42364702149723543
    yaw_rmse_mean: 0.3876677477258749
    yaw_rmse_std: 0.2387833292100796
    yaw_rmse_median: 0.3440488073948458
    yaw_rmse_iqr:
    - 0.21245232179461898
    - 0.506732622379875
    vehicle: aerial_manipulator
    task: hover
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
