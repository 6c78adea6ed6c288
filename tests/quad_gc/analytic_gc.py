"""A geometric controller fed the analytic reference (tests only): every derivative of the
reference in closed form from the Trajectory (quad_gc.reference_derivatives.
reference_from_trajectory) instead of the horizon fit, through the same law kernel
(quad_gc.geometric.geometric_law). Mode 'ff' without integral, as the tests use it."""

import torch

from quad_gc.controller import GeometricController
from quad_gc.geometric import GeometricOutput, geometric_law
from quad_gc.reference_derivatives import reference_from_trajectory
from quad_sim.control_interface import Observation
from quad_sim.tasks import Trajectory


class AnalyticReferenceController(GeometricController):
    """GeometricController(gains, vehicle, **options) whose law reads the analytic reference of
    `trajectory` at the observation's time."""

    def __init__(self, gains, vehicle, trajectory: Trajectory, **options):
        super().__init__(gains, vehicle, **options)
        if self.mode != "ff":
            raise ValueError(f"the analytic reference replaces mode 'ff', not '{self.mode}'")
        self.trajectory = trajectory

    def evaluate(self, observation: Observation) -> GeometricOutput:
        state = observation.state
        ref = reference_from_trajectory(self.trajectory, observation.time, self.ee_offset_b)
        zeros = torch.zeros(state.num, 3, dtype=self.dtype, device=state.position_w.device)
        return geometric_law(
            state.rotation_wb,
            state.position_w,
            state.velocity_w,
            state.omega_b,
            ref,
            zeros,
            self.gains,
            self.mass,
            self.inertia,
            self.plant,
            self.ff_derivatives,
            zeros,
            self.pid_style,
            self.control_dt,
        )
