# GC-Opt-Hover-None: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode none --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Hover-None --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-None.yaml
name: GC-Opt-Hover-None
vehicle: aerial_manipulator
mode: none
ff_derivatives: full
gains:
  kp_xy: 18.211028220914127
  kp_z: 25.889650419069863
  kv_xy: 6.010010944590201
  kv_z: 8.49943302809772
  kR_xy: 404.5829695679148
  kR_z: 11.713994540870862
  kw_xy: 13.838363744301228
  kw_z: 5.815025664124772
metadata:
  task: hover
  vehicle: aerial_manipulator
  dynamics: simple
  dr: 0.0
  mode: none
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
  study: GC-Opt-Hover-None-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Hover-None-aerial_manipulator-s0-n256.db
  trial: 241
  objective: 13.352785094254818
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 241
  best_tune_objective: 13.352785094254818
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    241: 13.370612
    240: 13.334312
    227: 13.318202
    249: 13.324135
    204: 13.336611
  val_reward: 13.370612
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode none --trials 250
    --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Hover-None --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-None.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:38:22Z'
  wall_time_s: 148.9
  tuning_wall_time_s: 148.8
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 13.357196651313314
    reward_std: 0.6008881821699773
    reward_median: 13.481392567679286
    reward_iqr:
    - 13.156250065263361
    - 13.707999420166017
    pos_rmse_mean: 0.35732978900579426
    pos_rmse_std: 0.1384465541455434
    pos_rmse_median: 0.3565607955079925
    pos_rmse_iqr:
    - 0.27960511523801446
    - 0.4276160126901086
    yaw_rmse_mean: 0.33641032203201543
    yaw_rmse_std: 0.18640879707530789
    yaw_rmse_median: 0.3196652269746234
    yaw_rmse_iqr:
    - 0.19616208614852573
    - 0.4510555641260214
    purpose: eval
    seed: 0
    task: hover
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_hover:
    episodes: 1000
    failures: 0
    reward_mean: 13.357198350665685
    reward_std: 0.6008863508386815
    reward_median: 13.48139327502808
    reward_iqr:
    - 13.156253081690558
    - 13.708000330254496
    pos_rmse_mean: 0.3573304539264576
    pos_rmse_std: 0.1384550954422108
    pos_rmse_median: 0.3565608059083393
    pos_rmse_iqr:
    - 0.27960516043490374
    - 0.42761604563544736
    yaw_rmse_mean: 0.3364093351441167
    yaw_rmse_std: 0.18640668215449085
    yaw_rmse_median: 0.31966520158156897
    yaw_rmse_iqr:
    - 0.19616199455526506
    - 0.4510555551730665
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
