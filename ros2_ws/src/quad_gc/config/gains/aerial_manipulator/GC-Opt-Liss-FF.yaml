# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: aerial_manipulator
mode: ff
ff_derivatives: full
gains:
  kp_xy: 23.78221561396839
  kp_z: 22.29375727859923
  kv_xy: 9.647651336525898
  kv_z: 8.735381842347675
  kR_xy: 725.5592716299514
  kR_z: 8.732425703459178
  kw_xy: 24.334419696595358
  kw_z: 3.423972095923487
metadata:
  task: lissajous
  vehicle: aerial_manipulator
  dynamics: simple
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
  study: GC-Opt-Liss-FF-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-aerial_manipulator-s0-n256.db
  trial: 215
  objective: 13.048081896482321
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 214
  best_tune_objective: 13.057327265976786
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    214: 13.017373
    231: 13.033926
    215: 13.051783
    246: 13.033836
    234: 13.015463
  val_reward: 13.051783
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode ff --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-FF.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:27:13Z'
  wall_time_s: 203.1
  tuning_wall_time_s: 203.1
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 12.937013029310549
    reward_std: 2.2408795057718796
    reward_median: 13.564294722557069
    reward_iqr:
    - 12.758646460346878
    - 14.003263182288968
    pos_rmse_mean: 0.13426951801678919
    pos_rmse_std: 0.1618496904080627
    pos_rmse_median: 0.10559571198964421
    pos_rmse_iqr:
    - 0.08296406481966219
    - 0.12824451911826656
    yaw_rmse_mean: 0.3835737831168098
    yaw_rmse_std: 0.2579934694592673
    yaw_rmse_median: 0.3317728111906576
    yaw_rmse_iqr:
    - 0.19018589487953955
    - 0.5313528017384268
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 12.937847094808145
    reward_std: 2.2411571376006973
    reward_median: 13.564404415876933
    reward_iqr:
    - 12.7592112010219
    - 14.003333496929312
    pos_rmse_mean: 0.13548738176944453
    pos_rmse_std: 0.17418951199915525
    pos_rmse_median: 0.10559525050146101
    pos_rmse_iqr:
    - 0.08296385372482368
    - 0.12824363633074143
    yaw_rmse_mean: 0.38389523851326385
    yaw_rmse_std: 0.25902726457217895
    yaw_rmse_median: 0.3317367502570898
    yaw_rmse_iqr:
    - 0.19010879872872632
    - 0.5313347143777112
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
