# GC-Man: hand-tuned gain set (pole placement), reference mode ff
name: GC-Man
vehicle: quadrotor
mode: ff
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
    = 10). Chosen on paper from these time-scale rules, never iterated on the objective or on any
    episodes (that is what GC-Opt does); ff_derivatives full (the default). Its held-out metrics on each
    task (1000 ''eval'' episodes, seed 0) are in eval_lissajous and eval_hover, written by python -m
    training.evaluate_gains.'
  study: null
  trial: null
  objective: null
  command: written by hand (see method)
  commit: f7a87b2
  date: '2026-12-14'
