# Search space of examples.cascaded_pid:make_controller for the generic tuner (training.tune;
# format: training/search_space.py). Units as in examples/cascaded_pid.py GAINS. The horizon
# feedforward (ff = 1) and the integral clamp (i_limit = 0.5 m s) stay at their defaults: ff is
# the reference information of mode FF, not a gain. The first 250 x 256 tune in a narrower
# space (kp <= 30, katt_xy <= 1000, max_tilt <= 1.2) chose kp_xy 25, katt_xy 874 and max_tilt
# 1.17, close to those bounds, so they were widened before the tune that is shipped.
parameters:
  kp_xy:    {low: 0.0, high: 60.0}            # 1/s^2
  kp_z:     {low: 0.0, high: 60.0}
  kd_xy:    {low: 0.0, high: 15.0}            # 1/s
  kd_z:     {low: 0.0, high: 15.0}
  ki_xy:    {low: 0.0, high: 5.0}             # 1/s^3
  ki_z:     {low: 0.0, high: 5.0}
  katt_xy:  {low: 10.0, high: 3000.0, log: true}   # 1/s^2
  katt_z:   {low: 1.0, high: 100.0, log: true}
  krate_xy: {low: 1.0, high: 100.0, log: true}     # 1/s
  krate_z:  {low: 0.5, high: 30.0, log: true}
  max_tilt: {low: 0.3, high: 1.45}            # rad (< pi/2)
