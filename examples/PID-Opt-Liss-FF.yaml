factory: examples.cascaded_pid:make_controller
params:
  mode: ff
  kp_xy: 25.228803903635608
  kp_z: 21.882775293942903
  kd_xy: 9.874451520363408
  kd_z: 7.8900157051765625
  ki_xy: 1.479460576591735
  ki_z: 0.1332396709082248
  katt_xy: 874.3626759631383
  katt_z: 68.93996611281965
  krate_xy: 58.98378327807039
  krate_z: 29.262199072468785
  max_tilt: 1.1713527826481902
metadata:
  name: cascaded_pid-Opt-Liss-FF
  controller: factory:examples.cascaded_pid:make_controller
  task: lissajous
  vehicle: quadrotor
  dynamics: simple
  dr: 0.0
  mode: ff
  optimisation: Opt (Optuna TPE)
  search_space:
    kp_xy:
      low: 0.0
      high: 30.0
      log: false
      integer: false
    kp_z:
      low: 0.0
      high: 30.0
      log: false
      integer: false
    kd_xy:
      low: 0.0
      high: 15.0
      log: false
      integer: false
    kd_z:
      low: 0.0
      high: 15.0
      log: false
      integer: false
    ki_xy:
      low: 0.0
      high: 5.0
      log: false
      integer: false
    ki_z:
      low: 0.0
      high: 5.0
      log: false
      integer: false
    katt_xy:
      low: 10.0
      high: 1000.0
      log: true
      integer: false
    katt_z:
      low: 1.0
      high: 100.0
      log: true
      integer: false
    krate_xy:
      low: 1.0
      high: 100.0
      log: true
      integer: false
    krate_z:
      low: 0.5
      high: 30.0
      log: true
      integer: false
    max_tilt:
      low: 0.3
      high: 1.2
      log: false
      integer: false
  study: cascaded_pid-Opt-Liss-FF-quadrotor-s0-n256
  storage: sqlite:///runs/tuning/cascaded_pid-Opt-Liss-FF-quadrotor-s0-n256.db
  trial: 204
  objective: 13.146303575656255
  objective_name: mean average reward (r/dt, delta_p = 0.1, squared kernel)
  best_tune_trial: 204
  best_tune_objective: 13.146303575656255
  selection: best 'val' reward (256 episodes, seed 0) of the 5 best trials on the
    tuning episodes
  val_rewards:
    '204': 13.25075
    '235': 13.249945
    '226': 13.248555
    '232': 13.242139
    '221': 13.22595
  val_reward: 13.25075
  trials_completed: 250
  episodes: 256
  episode_seed: 0
  episode_purpose: tune
  steps: 500
  batch: 10
  sampler: TPESampler(seed=0, constant_liar=True)
  dtype: float32
  device: cpu
  command: python -m training.tune --controller factory:examples.cascaded_pid:make_controller
    --space examples/cascaded_pid_space.yaml --vehicle quadrotor --task lissajous
    --mode ff --trials 250 --episodes 256 --seed 0 --out runs/tuning/PID-Opt-Liss-FF.yaml
    --no-progress
  commit: 65e60f56d2688a0b02bcf83e07d76ce07ed00cd6
  date: '2026-12-23T15:27:25Z'
  wall_time_s: 135.7
  tuning_wall_time_s: 133.4
  eval:
    episodes: 1000
    failures: 0
    reward_mean: 13.056741951343065
    reward_std: 2.5729996031404725
    reward_median: 13.790494474589824
    reward_iqr:
    - 13.343505018151365
    - 14.149886347942054
    pos_rmse_mean: 0.15042975406380535
    pos_rmse_std: 0.31669801878871684
    pos_rmse_median: 0.08497144700760459
    pos_rmse_iqr:
    - 0.0657916431873257
    - 0.10440705399495637
    yaw_rmse_mean: 0.4173360948033168
    yaw_rmse_std: 0.28138934933534615
    yaw_rmse_median: 0.38918275145999526
    yaw_rmse_iqr:
    - 0.1957795315706358
    - 0.5940916001892254
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
