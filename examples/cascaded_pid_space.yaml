# Search space of examples.cascaded_pid:make_controller for the generic tuner (training.tune;
# format: training/search_space.py). Units as in examples/cascaded_pid.py GAINS. The horizon
# feedforward (ff = 1) and the integral clamp (i_limit = 0.5 m s) stay at their defaults: ff is
# the reference information of mode FF, not a gain.
# Bounds check: the 250 x 256 tune in this space (commit 65e60f5) chose kp_xy 25, katt_xy 874 and
# max_tilt 1.17, near the upper bounds, so it was repeated in a wider space (kp <= 60,
# katt_xy <= 3000, max_tilt <= 1.45; commit 7a64282). That tune reached a lower 'val' reward
# (13.094 against 13.251) with kp_xy 29, katt_xy 1013, max_tilt 1.32, so these bounds stay and
# examples/PID-Opt-Liss-FF.yaml is the tune in this space (chosen on 'val' only).
parameters:
  kp_xy:    {low: 0.0, high: 30.0}            # 1/s^2
  kp_z:     {low: 0.0, high: 30.0}
  kd_xy:    {low: 0.0, high: 15.0}            # 1/s
  kd_z:     {low: 0.0, high: 15.0}
  ki_xy:    {low: 0.0, high: 5.0}             # 1/s^3
  ki_z:     {low: 0.0, high: 5.0}
  katt_xy:  {low: 10.0, high: 1000.0, log: true}   # 1/s^2
  katt_z:   {low: 1.0, high: 100.0, log: true}
  krate_xy: {low: 1.0, high: 100.0, log: true}     # 1/s
  krate_z:  {low: 0.5, high: 30.0, log: true}
  max_tilt: {low: 0.3, high: 1.2}             # rad
