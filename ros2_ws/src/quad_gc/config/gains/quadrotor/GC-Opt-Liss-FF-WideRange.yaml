# GC-Opt-Liss-FF-WideRange: produced by
#   python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --range-scale 2 --trials 250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-WideRange --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-WideRange.yaml
name: GC-Opt-Liss-FF-WideRange
vehicle: quadrotor
mode: ff
ff_derivatives: full
gains:
  kp_xy: 33.999859821824586
  kp_z: 91.44907384425667
  kv_xy: 7.805922283394348
  kv_z: 32.60532087896236
  kR_xy: 1047.9154357381517
  kR_z: 23.665582251459274
  kw_xy: 54.489398373793314
  kw_z: 8.292490280257283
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
    - 100.0
    kp_z:
    - 0.0
    - 100.0
    kv_xy:
    - 0.0
    - 40.0
    kv_z:
    - 0.0
    - 40.0
    kR_xy:
    - 0.0
    - 2000.0
    kR_z:
    - 0.0
    - 40.0
    kw_xy:
    - 0.0
    - 400.0
    kw_z:
    - 0.0
    - 20.0
  study: GC-Opt-Liss-FF-quadrotor-s0-n256-range2
  storage: sqlite:///runs/tuning/GC-Opt-Liss-FF-quadrotor-s0-n256-range2.db
  trial: 200
  objective: 13.496937846506025
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 234
  best_tune_objective: 13.498804854458818
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the tuning episodes
  val_rewards:
    234: 13.495929
    215: 13.513204
    242: 13.511055
    200: 13.531083
    245: 13.50451
  val_reward: 13.531083
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune_gc --vehicle quadrotor --task lissajous --mode ff --range-scale 2 --trials
    250 --episodes 256 --seed 0 --batch 10 --threads 1 --name GC-Opt-Liss-FF-WideRange --out ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF-WideRange.yaml
  commit: 28f4775dede368500fe69c17a930700fbcf86f42
  date: '2026-12-15T21:43:48Z'
  wall_time_s: 158.4
  tuning_wall_time_s: 158.4
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 13.37118693268382
    reward_std: 2.3771273306695995
    reward_median: 13.986139118134975
    reward_iqr:
    - 13.452837218284607
    - 14.312063679661602
    pos_rmse_mean: 0.11819100233508123
    pos_rmse_std: 0.2406075242436629
    pos_rmse_median: 0.07879455088722967
    pos_rmse_iqr:
    - 0.06074353464148924
    - 0.09749875704112289
    yaw_rmse_mean: 0.4286639574416463
    yaw_rmse_std: 0.30364087075109547
    yaw_rmse_median: 0.3647583131652987
    yaw_rmse_iqr:
    - 0.19857621483535823
    - 0.5787533961778699
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 13.380369890208833
    reward_std: 2.326939144152591
    reward_median: 13.98603820623811
    reward_iqr:
    - 13.45282587533913
    - 14.31205778816904
    pos_rmse_mean: 0.11784005688280386
    pos_rmse_std: 0.23825442311491168
    pos_rmse_median: 0.07879448692033839
    pos_rmse_iqr:
    - 0.06074354973654197
    - 0.09749909989903535
    yaw_rmse_mean: 0.42822131352264214
    yaw_rmse_std: 0.30270608212966416
    yaw_rmse_median: 0.36475999337374165
    yaw_rmse_iqr:
    - 0.19857408779295227
    - 0.578752924092178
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
