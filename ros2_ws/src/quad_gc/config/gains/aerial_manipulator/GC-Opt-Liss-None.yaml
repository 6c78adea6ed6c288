# GC-Opt-Liss-None: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-None --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
name: GC-Opt-Liss-None
vehicle: aerial_manipulator
mode: none
ff_derivatives: full
gains:
  kp_xy: 25.717778917933362
  kp_z: 27.740008102267176
  kv_xy: 13.469775400465451
  kv_z: 7.840558933832844
  kR_xy: 775.0292996622737
  kR_z: 6.683522175457164
  kw_xy: 33.65427129127657
  kw_z: 4.747317219735993
metadata:
  task: lissajous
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
  study: GC-Opt-Liss-None-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-None-aerial_manipulator-s0-n256.db
  trial: 226
  objective: 8.852733014788242
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 226
  best_tune_objective: 8.852733014788242
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    226: 8.825575
    233: 8.52955
    218: 8.790986
    220: 8.808632
    181: 8.794723
  val_reward: 8.825575
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode none --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-None --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-None.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:29:57Z'
  wall_time_s: 155.3
  tuning_wall_time_s: 155.3
  eval:
    episodes: 1000
    failures: 1
    reward_mean: 8.502311073308345
    reward_std: 4.562361350883828
    reward_median: 9.529456260064617
    reward_iqr:
    - 6.101899759143591
    - 11.862123477578162
    pos_rmse_mean: 0.31342382979523414
    pos_rmse_std: 0.4458668876521689
    pos_rmse_median: 0.20198579742853523
    pos_rmse_iqr:
    - 0.1399642974170292
    - 0.29420610957677995
    yaw_rmse_mean: 0.5150727322477778
    yaw_rmse_std: 0.33670243275986295
    yaw_rmse_median: 0.45586460007872476
    yaw_rmse_iqr:
    - 0.2700867592444287
    - 0.6738482371736239
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 1
    reward_mean: 8.502167440625412
    reward_std: 4.5622507286036065
    reward_median: 9.529471012108374
    reward_iqr:
    - 6.101900517540557
    - 11.862125992752109
    pos_rmse_mean: 0.3112394378743872
    pos_rmse_std: 0.44067294906337695
    pos_rmse_median: 0.20197461833304756
    pos_rmse_iqr:
    - 0.13993436224269876
    - 0.29398069979913244
    yaw_rmse_mean: 0.5127759747201383
    yaw_rmse_std: 0.3290527769478332
    yaw_rmse_median: 0.45550589416267945
    yaw_rmse_iqr:
    - 0.2696413296389747
    - 0.6711666854097749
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
