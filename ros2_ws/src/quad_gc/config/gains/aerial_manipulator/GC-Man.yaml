# GC-Man: hand-tuned gain set (pole placement), reference mode ff
name: GC-Man
vehicle: aerial_manipulator
mode: ff
ff_derivatives: full
gains:
  kp_xy: 16.0
  kp_z: 25.0
  kv_xy: 8.0
  kv_z: 10.0
  kR_xy: 400.0
  kR_z: 9.0
  kw_xy: 40.0
  kw_z: 6.0
metadata:
  optimisation: Man (hand-tuned)
  vehicle: aerial_manipulator
  mode: ff
  task: any (task-independent)
  dynamics: simple
  dr: 0.0
  method: 'hand-tuned by pole placement, each loop a critically damped second-order system (gain = w_n^2,
    damping gain = 2 w_n): attitude roll/pitch w_n = 20 rad/s (kR_xy = 400, kw_xy = 40; 0.3 rad error
    -> 0.37 N m, within the 0.5 N m limit); yaw w_n = 3 rad/s (kR_z = 9, kw_z = 6; the 0.025 N m yaw limit
    allows only 5.5 rad/s^2, so faster yaw saturates); position xy w_n = 4 rad/s (kp_xy = 16, kv_xy =
    8; 5x slower than attitude, timescale separation of the cascade); z w_n = 5 rad/s (kp_z = 25, kv_z
    = 10). Chosen on paper from these time-scale rules, never iterated on the objective or on any episodes
    (that is what GC-Opt does); ff_derivatives full (the default). Its held-out metrics on each task (1000
    ''eval'' episodes, seed 0) are in eval_lissajous and eval_hover, written by python -m training.evaluate_gains.'
  study: null
  trial: null
  objective: null
  command: written by hand (see method)
  commit: f7a87b2
  date: '2026-12-14'
  eval_lissajous: &id001
    episodes: 1000
    failures: 0
    reward_mean: 12.499135405946669
    reward_std: 2.2449545109273585
    reward_median: 13.17625212854892
    reward_iqr:
    - 12.114779476427472
    - 13.796364051779731
    pos_rmse_mean: 0.14774503917052637
    pos_rmse_std: 0.15893224765508426
    pos_rmse_median: 0.11586846601698955
    pos_rmse_iqr:
    - 0.09159841808822615
    - 0.14537145929978257
    yaw_rmse_mean: 0.47678708386130125
    yaw_rmse_std: 0.33596883518775605
    yaw_rmse_median: 0.4049689782965207
    yaw_rmse_iqr:
    - 0.21341644907564716
    - 0.6655255717308279
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.732714338020994
    reward_std: 1.0883077422819094
    reward_median: 13.02194549944997
    reward_iqr:
    - 12.435050085753202
    - 13.38271295176074
    pos_rmse_mean: 0.3943215575811248
    pos_rmse_std: 0.14341439643397408
    pos_rmse_median: 0.3949871224644936
    pos_rmse_iqr:
    - 0.30665334790188487
    - 0.4709861679954471
    yaw_rmse_mean: 0.4103808826374409
    yaw_rmse_std: 0.29662789659316435
    yaw_rmse_median: 0.3471241443571892
    yaw_rmse_iqr:
    - 0.18503356397372173
    - 0.5920839158985793
    purpose: eval
    seed: 0
    task: hover
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval: *id001
  eval_float64_lissajous:
    episodes: 1000
    failures: 0
    reward_mean: 12.499353765432087
    reward_std: 2.244211996267028
    reward_median: 13.17631548556963
    reward_iqr:
    - 12.11487121349083
    - 13.796380537913183
    pos_rmse_mean: 0.14773705232695597
    pos_rmse_std: 0.15888588338743204
    pos_rmse_median: 0.11587228829354815
    pos_rmse_iqr:
    - 0.09159875167240869
    - 0.14537301087117355
    yaw_rmse_mean: 0.4767965750536499
    yaw_rmse_std: 0.3359439714524808
    yaw_rmse_median: 0.40496441153411356
    yaw_rmse_iqr:
    - 0.21342567275631755
    - 0.6655070476718864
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
  eval_float64_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.732713552226029
    reward_std: 1.088329597716356
    reward_median: 13.021947522366435
    reward_iqr:
    - 12.435050922042988
    - 13.38271574043407
    pos_rmse_mean: 0.39432157092502224
    pos_rmse_std: 0.14341430955634987
    pos_rmse_median: 0.39498709927769127
    pos_rmse_iqr:
    - 0.30665334770986935
    - 0.4709861536446796
    yaw_rmse_mean: 0.4103811745373772
    yaw_rmse_std: 0.2966291446806262
    yaw_rmse_median: 0.3471234291524451
    yaw_rmse_iqr:
    - 0.18503360033867117
    - 0.5920838517615901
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
