"""Geometric (SE(3)) tracking controller, pure and batched (no rclpy here except gc_node).

- gains: GainSet (frozen, 8 gains + integral gains), YAML files with metadata, load_gains(NAME|FILE)
- reference_derivatives: the COM reference and its derivatives per reference mode (ff/none/pid)
- geometric: the control law (yaw-then-tilt R_d, w_d and dw_d by jets, Lee moments)
- controller: GeometricController (reset(mask), act(observation) -> wrench)
"""
