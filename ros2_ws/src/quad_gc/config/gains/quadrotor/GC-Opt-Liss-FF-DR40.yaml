# GC-Opt-Liss-FF-DR40: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.4 --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR40 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
name: GC-Opt-Liss-FF-DR40
vehicle: quadrotor
mode: ff
ff_derivatives: full
gains:
  kp_xy: 20.88935110399327
  kp_z: 36.836793557024095
  kv_xy: 9.410827382808717
  kv_z: 8.324033440366351
  kR_xy: 700.6228401820993
  kR_z: 7.7372675963105655
  kw_xy: 32.37550417953995
  kw_z: 3.219851730018896
metadata:
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.4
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
  study: GC-Opt-Liss-FF-DR40-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-DR40-quadrotor-s0-n256.db
  trial: 235
  objective: 12.370546842123655
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 235
  best_tune_objective: 12.370546842123655
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    235: 12.365642
    240: 12.29883
    245: 12.304923
    233: 12.27585
    225: 12.260772
  val_reward: 12.365642
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --dr 0.4 --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-DR40 --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-DR40.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:20:09Z'
  wall_time_s: 183.8
  tuning_wall_time_s: 183.8
  eval:
    episodes: 1000
    failures: 1
    reward_mean: 12.115422954147313
    reward_std: 3.288360828570986
    reward_median: 12.979827769348397
    reward_iqr:
    - 11.973290950164198
    - 13.621759993478657
    pos_rmse_mean: 0.19626280309385913
    pos_rmse_std: 0.3908647709993878
    pos_rmse_median: 0.11377441456912794
    pos_rmse_iqr:
    - 0.09147915875862699
    - 0.1373987979814556
    yaw_rmse_mean: 0.459473898637748
    yaw_rmse_std: 0.3201764632567255
    yaw_rmse_median: 0.3920149243115467
    yaw_rmse_iqr:
    - 0.2124699815985352
    - 0.6392656822433702
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.4
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 12.13475633811059
    reward_std: 3.103541840454563
    reward_median: 12.979767482816715
    reward_iqr:
    - 11.97536603963507
    - 13.621619598484413
    pos_rmse_mean: 0.1961925084409019
    pos_rmse_std: 0.3845015168176846
    pos_rmse_median: 0.11377455849681298
    pos_rmse_iqr:
    - 0.09148027822747203
    - 0.13739725789563018
    yaw_rmse_mean: 0.4600985466625097
    yaw_rmse_std: 0.32219780439144924
    yaw_rmse_median: 0.3920118158771989
    yaw_rmse_iqr:
    - 0.21248264014360174
    - 0.6390523485436822
    vehicle: quadrotor
    task: lissajous
    dynamics: simple
    dr_level: 0.4
    purpose: eval
    seed: 0
    steps: 500
    point: com
    delta_p: 0.1
    kernel: squared
    dtype: float64
  eval_commit: e7dc9557d6054f2cf5124832712be681130099f3
