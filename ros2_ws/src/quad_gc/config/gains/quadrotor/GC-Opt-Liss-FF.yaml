# GC-Opt-Liss-FF: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF.yaml
name: GC-Opt-Liss-FF
vehicle: quadrotor
mode: ff
ff_derivatives: full
gains:
  kp_xy: 19.703978077886855
  kp_z: 21.633963266543258
  kv_xy: 5.142415623927288
  kv_z: 11.028209673748535
  kR_xy: 970.7640032243428
  kR_z: 9.861738110019955
  kw_xy: 30.088171767589373
  kw_z: 4.067366252166326
metadata:
  task: lissajous
  vehicle: quadrotor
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
  study: GC-Opt-Liss-FF-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-quadrotor-s0-n256.db
  trial: 220
  objective: 13.437627312824926
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 240
  best_tune_objective: 13.451785980680189
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    240: 13.502641
    234: 13.495133
    246: 13.469725
    248: 13.484997
    220: 13.514839
  val_reward: 13.514839
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --trials 250 --episodes
    256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF.yaml
  commit: f042d42a00d8f1ed8ca58da3f2688d4774cb8806
  date: '2026-12-15T21:13:46Z'
  wall_time_s: 171.7
  tuning_wall_time_s: 171.7
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 13.392156594121007
    reward_std: 2.0084683771853724
    reward_median: 13.928274298116566
    reward_iqr:
    - 13.448351625436917
    - 14.227972983360292
    pos_rmse_mean: 0.1122413627623473
    pos_rmse_std: 0.1637550607646037
    pos_rmse_median: 0.0875251730760688
    pos_rmse_iqr:
    - 0.0679242647383225
    - 0.10629118396783861
    yaw_rmse_mean: 0.38731997710582183
    yaw_rmse_std: 0.273312510257883
    yaw_rmse_median: 0.3277166992256224
    yaw_rmse_iqr:
    - 0.17708533355986258
    - 0.534058763873131
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 1
    reward_mean: 13.370435034105949
    reward_std: 2.2396901758027794
    reward_median: 13.928115519562496
    reward_iqr:
    - 13.448478088897254
    - 14.228481523420937
    pos_rmse_mean: 0.1089689604868638
    pos_rmse_std: 0.12909780192557516
    pos_rmse_median: 0.08750160579485622
    pos_rmse_iqr:
    - 0.06791425249548641
    - 0.10616439302905084
    yaw_rmse_mean: 0.3872996653146295
    yaw_rmse_std: 0.27433135471124404
    yaw_rmse_median: 0.32722432851571415
    yaw_rmse_iqr:
    - 0.17725760584985256
    - 0.5333912533748948
    vehicle: quadrotor
    task: lissajous
    dynamics: simple
    dr_level: 0.0
    purpose: eval
    seed: 0
    steps: 500
    point: com
    delta_p: 0.1
    kernel: squared
    dtype: float64
  eval_commit: e7dc9557d6054f2cf5124832712be681130099f3
