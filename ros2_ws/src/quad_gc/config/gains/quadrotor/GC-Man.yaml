# GC-Man: hand-tuned gain set (pole placement), reference mode ff
name: GC-Man
vehicle: quadrotor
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
  vehicle: quadrotor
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
    reward_mean: 12.925318239438068
    reward_std: 2.0634469525027077
    reward_median: 13.545700396694244
    reward_iqr:
    - 12.793055668227375
    - 14.001739531014113
    pos_rmse_mean: 0.13051848229010513
    pos_rmse_std: 0.15339418516591083
    pos_rmse_median: 0.10120006825412953
    pos_rmse_iqr:
    - 0.07782182255888924
    - 0.1263836572811785
    yaw_rmse_mean: 0.4819541252019999
    yaw_rmse_std: 0.34491662881777696
    yaw_rmse_median: 0.4034926321614738
    yaw_rmse_iqr:
    - 0.21088869372663815
    - 0.6726840343545905
    purpose: eval
    seed: 0
    task: lissajous
    dynamics: simple
    dr: 0.0
    delta_p: 0.1
  eval_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.838627836110465
    reward_std: 0.8690881866527363
    reward_median: 13.062083672900684
    reward_iqr:
    - 12.548189193814993
    - 13.378519309412688
    pos_rmse_mean: 0.3916580125033025
    pos_rmse_std: 0.14409794294865896
    pos_rmse_median: 0.39106477287700564
    pos_rmse_iqr:
    - 0.30441203677960393
    - 0.46782491568185613
    yaw_rmse_mean: 0.4069745893001412
    yaw_rmse_std: 0.2951012580185229
    yaw_rmse_median: 0.3467539590345503
    yaw_rmse_iqr:
    - 0.18380077506094264
    - 0.5858521360214626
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
    reward_mean: 12.92481294233135
    reward_std: 2.0668275069260544
    reward_median: 13.545954191455206
    reward_iqr:
    - 12.7931074436692
    - 14.001858721804226
    pos_rmse_mean: 0.13031150710949574
    pos_rmse_std: 0.15142504998890516
    pos_rmse_median: 0.10120002731154831
    pos_rmse_iqr:
    - 0.07782180506146537
    - 0.12638354124221168
    yaw_rmse_mean: 0.4820409652326689
    yaw_rmse_std: 0.3450652608159372
    yaw_rmse_median: 0.40348518380852616
    yaw_rmse_iqr:
    - 0.2109936837868838
    - 0.6726616634093966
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
  eval_float64_hover:
    episodes: 1000
    failures: 0
    reward_mean: 12.838629934021647
    reward_std: 0.8690827617245295
    reward_median: 13.062085347670978
    reward_iqr:
    - 12.548192884703731
    - 13.378522964013062
    pos_rmse_mean: 0.3916580080112601
    pos_rmse_std: 0.14409786796644553
    pos_rmse_median: 0.39106479234867475
    pos_rmse_iqr:
    - 0.3044120470041624
    - 0.4678250106479991
    yaw_rmse_mean: 0.40697458448941715
    yaw_rmse_std: 0.2951006849747589
    yaw_rmse_median: 0.3467534187279385
    yaw_rmse_iqr:
    - 0.1838006992260446
    - 0.5858520758138221
    vehicle: quadrotor
    task: hover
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
