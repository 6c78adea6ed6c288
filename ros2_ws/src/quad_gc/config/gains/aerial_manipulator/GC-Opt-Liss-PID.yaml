# GC-Opt-Liss-PID: produced by
#   python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-PID --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
name: GC-Opt-Liss-PID
vehicle: aerial_manipulator
mode: pid
ff_derivatives: full
pid_style: project
gains:
  kp_xy: 49.71101916572248
  kp_z: 49.1541314317292
  kv_xy: 9.655841762703334
  kv_z: 12.560559585444603
  kR_xy: 656.1750770624628
  kR_z: 19.63895444265346
  kw_xy: 31.13139124265893
  kw_z: 9.631830778705595
  ki_xy: 47.17271208168055
  ki_z: 4.941308222121596
metadata:
  task: lissajous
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
  study: GC-Opt-Liss-PID-aerial_manipulator-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-PID-aerial_manipulator-s0-n256.db
  trial: 205
  objective: 10.385261733935247
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 234
  best_tune_objective: 10.386695997810758
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    234: 10.349547
    205: 10.352615
    248: 10.345563
    240: 10.095471
    236: 10.313352
  val_reward: 10.352615
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle aerial_manipulator --task lissajous --mode pid --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-PID --out ros2_ws/src/quad_gc/config/gains/aerial_manipulator/GC-Opt-Liss-PID.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:32:51Z'
  wall_time_s: 164.6
  tuning_wall_time_s: 164.6
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 10.150843438575942
    reward_std: 3.900599941973409
    reward_median: 11.357910266216845
    reward_iqr:
    - 8.303872280506416
    - 13.130856157001109
    pos_rmse_mean: 0.271404355235877
    pos_rmse_std: 0.4552680963617641
    pos_rmse_median: 0.16184687744714157
    pos_rmse_iqr:
    - 0.1134626545188263
    - 0.236838097449263
    yaw_rmse_mean: 0.47509794107199127
    yaw_rmse_std: 0.3142969769036698
    yaw_rmse_median: 0.40597004130799685
    yaw_rmse_iqr:
    - 0.24550291716037284
    - 0.6347700786586024
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 10.150953326894314
    reward_std: 3.900049618933425
    reward_median: 11.357912562712809
    reward_iqr:
    - 8.303868636739658
    - 13.13085590289659
    pos_rmse_mean: 0.2714666879693016
    pos_rmse_std: 0.4557602567276703
    pos_rmse_median: 0.1618468671495615
    pos_rmse_iqr:
    - 0.11346263525134669
    - 0.23683804541684467
    yaw_rmse_mean: 0.4751469562494531
    yaw_rmse_std: 0.3143583381806112
    yaw_rmse_median: 0.4059755984507708
    yaw_rmse_iqr:
    - 0.2455028365881246
    - 0.634774040701545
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
