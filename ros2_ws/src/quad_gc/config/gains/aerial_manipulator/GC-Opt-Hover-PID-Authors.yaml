# GC-Opt-Hover-PID-Authors: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --pid-style authors --trials 250 --episodes 256 --seed 0 --workers 2 --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID-Authors.yaml
name: GC-Opt-Hover-PID-Authors
vehicle: aerial_manipulator
mode: pid
ff_derivatives: full
pid_style: authors
gains:
  kp_xy: 24.32505253828587
  kp_z: 47.35037271917663
  kv_xy: 5.660161448770201
  kv_z: 18.78489612826074
  kR_xy: 881.743801857725
  kR_z: 15.182036586453822
  kw_xy: 33.50720271299518
  kw_z: 7.592312495426839
  ki_xy: 0.4318919287973235
  ki_z: 35.887565162462195
  ki_R_xy: 850.2574868891179
  ki_R_z: 2.73938294766506
metadata:
  task: hover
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
  study: GC-Opt-Hover-PID-Authors-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Hover-PID-Authors-aerial_manipulator-s0-n256.db
  trial: 246
  objective: 12.259043777483871
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 228
  best_tune_objective: 12.301494606112326
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    228: 12.273673
    164: 12.310734
    191: 12.256279
    243: 12.303724
    246: 12.340155
  val_reward: 12.340155
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task hover --mode pid --pid-style
    authors --trials 250 --episodes 256 --seed 0 --workers 2 --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Hover-PID-Authors.yaml
  commit: 7c6c2c388d0dd90e3ac1aaf9517f0c95d145b0e6-dirty
  date: '2026-12-19T00:36:27Z'
  wall_time_s: 127.6
  tuning_wall_time_s: 127.6
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 12.228541045460842
    reward_std: 1.2058552244404217
    reward_median: 12.375017181873321
    reward_iqr:
    - 11.48981444002688
    - 13.210155044093728
    pos_rmse_mean: 0.353999827513887
    pos_rmse_std: 0.13221703235270607
    pos_rmse_median: 0.3486076677460057
    pos_rmse_iqr:
    - 0.2760195853603654
    - 0.4253076509800734
    yaw_rmse_mean: 0.4018334878961714
    yaw_rmse_std: 0.23422711749574593
    yaw_rmse_median: 0.3559805521340282
    yaw_rmse_iqr:
    - 0.23274720646545058
    - 0.5337153770955254
    purpose: eval
    seed: 0
    task: hover
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.228495213270477
    reward_std: 1.2060492112131962
    reward_median: 12.375017775722903
    reward_iqr:
    - 11.489826178518646
    - 13.21015450672063
    pos_rmse_mean: 0.3539999684883845
    pos_rmse_std: 0.13221764684359213
    pos_rmse_median: 0.34860767319852415
    pos_rmse_iqr:
    - 0.27601958149674294
    - 0.4253076597377354
    yaw_rmse_mean: 0.4018419830717776
    yaw_rmse_std: 0.23423738890592513
    yaw_rmse_median: 0.35598057566694985
    yaw_rmse_iqr:
    - 0.2327478101160179
    - 0.533715852897502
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
