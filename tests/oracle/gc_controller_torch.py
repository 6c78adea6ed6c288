"""Test oracle: the former eager-torch quad_gc.controller (not a production path).

GeometricController: the batched GC behind the shared Controller interface
(quad_sim.controller): `reset(mask)`, `act(observation) -> wrench (N, 4)`.

It holds constants (gains as tensors, the NOMINAL vehicle model: mass, inertia, limits — never
the randomised plant) and its per-vehicle memory (the position-error integral of mode 'pid').
One control step is the pure function `control_step`, optionally wrapped by torch.compile."""

from collections.abc import Sequence

import torch

from quad_gc.gains import GainSet
from quad_sim.controller import Observation
from quad_sim.state import make_plant
from quad_sim.tasks import CONTROL_DT, HORIZON, Trajectory
from quad_sim.vehicles import VehicleParams
from tests.oracle.geometric_torch import (
    FF_DERIVATIVES,
    GainTensors,
    GeometricOutput,
    geometric_law,
    update_integral,
)
from tests.oracle.reference_torch import (
    fit_weights,
    reference_from_trajectory,
    reference_from_window,
)


def gain_tensors(gains: GainSet | Sequence[GainSet], repeat: int = 1, device=None,
                 dtype=torch.float32) -> GainTensors:
    """Gain tensors of one set ((3,) each), or of several sets each repeated `repeat` times
    ((len(gains) * repeat, 3) each: vehicle i uses set i // repeat)."""
    single = isinstance(gains, GainSet)
    sets = [gains] if single else list(gains)
    rows = {k: [] for k in ("kp", "kv", "kR", "kw", "ki")}
    for g in sets:
        for key, xy, z in (("kp", g.kp_xy, g.kp_z), ("kv", g.kv_xy, g.kv_z),
                           ("kR", g.kR_xy, g.kR_z), ("kw", g.kw_xy, g.kw_z),
                           ("ki", g.ki_xy if g.mode == "pid" else 0.0,
                            g.ki_z if g.mode == "pid" else 0.0)):
            rows[key].append((xy, xy, z))
    out = {}
    for key, vals in rows.items():
        t = torch.tensor(vals, device=device, dtype=dtype)
        out[key] = t[0] if single else t.repeat_interleave(repeat, 0)
    return GainTensors(**out)


def control_step(state, window, integral, gains: GainTensors, mass, inertia, plant, weights,
                 ee_offset_b, mode: str, dt: float, analytic=None, ff_derivatives: str = "full"):
    """One control step (pure): (GeometricOutput, new integral (N, 3)).

    mode, ff_derivatives and ee handling are Python constants; analytic: optional FlatReference
    that replaces the one estimated from the window (tests)."""
    ref = analytic if analytic is not None else reference_from_window(
        window, mode, ee_offset_b, weights, dt)
    if mode == "pid":
        integral = update_integral(integral, state.position_w - ref.position, gains.ki, dt)
    out = geometric_law(state.rotation_wb, state.position_w, state.velocity_w, state.omega_b,
                        ref, integral, gains, mass, inertia, plant, ff_derivatives)
    return out, integral


_COMPILED = {}


def _compiled_step():
    if "step" not in _COMPILED:
        _COMPILED["step"] = torch.compile(control_step, dynamic=False)
    return _COMPILED["step"]


class GeometricController:
    """Batched geometric controller.

    gains: a GainSet (its `mode` selects the reference information, its `ff_derivatives` what
    w_d and dw_d differentiate) or, for batched tuning, a GainTensors with (N, 3) rows plus `mode`
    (and `ff_derivatives`, default 'full'). reference_point: 'ee' when the observed reference
    is that of the end-effector (default for a manipulator), 'com' otherwise.
    trajectory: if given, the reference derivatives are analytic (tests) instead of estimated."""

    def __init__(self, gains: GainSet | GainTensors, vehicle: VehicleParams, *,
                 mode: str | None = None, device=None, dtype=torch.float32, compiled: bool = False,
                 reference_point: str | None = None, trajectory: Trajectory | None = None,
                 horizon: int = HORIZON, control_dt: float = CONTROL_DT,
                 ff_derivatives: str | None = None):
        if isinstance(gains, GainSet):
            self.gain_set = gains
            mode = mode or gains.mode
            ff_derivatives = ff_derivatives or gains.ff_derivatives
            if mode == "pid" and gains.mode != "pid":
                raise ValueError(f"mode 'pid' needs integral gains: gain set '{gains.name}' is "
                                 f"a '{gains.mode}' set (use a GC-Opt-*-PID set)")
            if gains.vehicle != vehicle.name:
                raise ValueError(f"gain set '{gains.name}' is for vehicle '{gains.vehicle}', "
                                 f"not '{vehicle.name}'")
            gains = gain_tensors(gains, device=device, dtype=dtype)
        else:
            self.gain_set = None
            if mode is None:
                raise ValueError("mode is required with GainTensors")
        if mode not in ("ff", "none", "pid"):
            raise ValueError(f"GC mode must be 'ff', 'none' or 'pid', got '{mode}'")
        ff_derivatives = ff_derivatives or "full"
        if ff_derivatives not in FF_DERIVATIVES:
            raise ValueError(f"GC ff_derivatives must be one of {FF_DERIVATIVES}, got "
                             f"'{ff_derivatives}'")
        self.mode = mode
        self.ff_derivatives = ff_derivatives
        self.gains = gains
        self.vehicle = vehicle
        self.device, self.dtype = device, dtype
        self.control_dt = control_dt
        point = reference_point or ("ee" if vehicle.is_manipulator else "com")
        if point not in ("ee", "com"):
            raise ValueError(f"reference_point must be 'ee' or 'com', got '{point}'")
        self.reference_point = point
        kw = dict(device=device, dtype=dtype)
        self.plant = make_plant(vehicle, 1, device=device, dtype=dtype)   # nominal model
        self.mass = float(vehicle.mass)
        self.inertia = torch.tensor(vehicle.inertia, **kw)
        self.ee_offset_b = (torch.tensor(vehicle.ee_offset, **kw)
                            if point == "ee" and vehicle.is_manipulator else None)
        self.weights = fit_weights(horizon, control_dt, device=device, dtype=dtype)
        self.trajectory = trajectory
        self.compiled = compiled
        self.integral = None

    def reset(self, mask: torch.Tensor) -> None:
        n = mask.shape[0]
        if self.integral is None or self.integral.shape[0] != n:
            self.integral = torch.zeros(n, 3, device=mask.device, dtype=self.dtype)
        else:
            self.integral = torch.where(mask[:, None], torch.zeros_like(self.integral),
                                        self.integral)

    def act(self, observation: Observation) -> torch.Tensor:
        return self.evaluate(observation).wrench

    def evaluate(self, observation: Observation) -> GeometricOutput:
        """The whole law output of this control step (act() returns its wrench)."""
        state = observation.state
        n = state.position_w.shape[0]
        if self.integral is None or self.integral.shape[0] != n:
            self.integral = torch.zeros(n, 3, device=state.position_w.device, dtype=self.dtype)
        analytic = None
        if self.trajectory is not None:
            analytic = reference_from_trajectory(self.trajectory, observation.time,
                                                 self.ee_offset_b)
            if self.mode != "ff":
                analytic = None
        fn = _compiled_step() if self.compiled else control_step
        out, self.integral = fn(state, observation.reference, self.integral, self.gains,
                                self.mass, self.inertia, self.plant, self.weights,
                                self.ee_offset_b, self.mode, self.control_dt, analytic,
                                self.ff_derivatives)
        return out
