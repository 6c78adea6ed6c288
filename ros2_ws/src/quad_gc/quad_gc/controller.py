"""GeometricController: the batched GC behind the shared Controller interface
(quad_sim.control_interface): `reset(mask)`, `act(observation) -> wrench (N, 4)`.

It holds constants (gains as tensors, the NOMINAL vehicle model: mass, inertia, limits — never
the randomised plant) and its per-vehicle memory (mode 'pid': `integral`, (N, 6) = int(e_p) dt
(m s, world) and int(e_R) dt (rad s, body; the authors' pid_style only)).
One control step is the pure function `control_step`: one fused Warp kernel per step (reference
fit from the horizon, EE -> COM conversion, integral, law, clip), one thread per vehicle."""

from collections.abc import Sequence

import torch

from quad_gc import geometric
from quad_gc import reference_derivatives as refs
from quad_gc.gains import GainSet
from quad_gc.geometric import (
    FF_DERIVATIVES,
    PID_STYLES,
    GainTensors,
    GeometricOutput,
    check_pid_style,
    gain_args,
    unpack_output,
)
from quad_gc.reference_derivatives import fit_weights
from quad_sim.control_interface import Observation
from quad_sim.state import make_plant
from quad_sim.tasks import CONTROL_DT, HORIZON
from quad_sim.vehicles import VehicleParams, vehicle_mismatch
from quad_sim.warp_core import Kernel, as_dtype


def gain_tensors(
    gains: GainSet | Sequence[GainSet], repeat: int = 1, device=None, dtype=torch.float32
) -> GainTensors:
    """Gain tensors of one set ((3,) each), or of several sets each repeated `repeat` times
    ((len(gains) * repeat, 3) each: vehicle i uses set i // repeat)."""
    single = isinstance(gains, GainSet)
    sets = [gains] if single else list(gains)
    rows = {k: [] for k in ("kp", "kv", "kR", "kw", "ki", "ki_r")}
    for g in sets:
        pid = g.mode == "pid"
        authors = pid and g.pid_style == "authors"
        for key, xy, z in (
            ("kp", g.kp_xy, g.kp_z),
            ("kv", g.kv_xy, g.kv_z),
            ("kR", g.kR_xy, g.kR_z),
            ("kw", g.kw_xy, g.kw_z),
            ("ki", g.ki_xy if pid else 0.0, g.ki_z if pid else 0.0),
            ("ki_r", g.ki_R_xy if authors else 0.0, g.ki_R_z if authors else 0.0),
        ):
            rows[key].append((xy, xy, z))
    out = {}
    for key, vals in rows.items():
        t = torch.tensor(vals, device=device, dtype=dtype)
        out[key] = t[0] if single else t.repeat_interleave(repeat, 0)
    return GainTensors(**out)


def _control_kernel():
    from quad_gc import gc_kernels

    return gc_kernels.control_kernel


_CONTROL = Kernel(_control_kernel)


PID_CODES = {"project": 1, "authors": 2}
"""PID_STYLES as the control kernel's integer argument `pid` (0: mode without integral)."""
INTEGRAL_SIZE = 6
"""Columns of the integral memory: int(e_p) dt (m s, world), int(e_R) dt (rad s, body)."""


def control_step(
    state,
    window,
    integral,
    gains: GainTensors,
    mass,
    inertia,
    plant,
    weights,
    ee_offset_b,
    mode: str,
    dt: float,
    ff_derivatives: str = "full",
    pid_style: str = "project",
):
    """One control step (pure): (GeometricOutput, new integral (N, INTEGRAL_SIZE)).

    pid_style: the integral style of mode 'pid' (ignored in the other modes)."""
    if mode not in refs.MODE_CODES:
        raise ValueError(f"reference mode must be 'ff', 'none' or 'pid', got '{mode}'")
    check_pid_style(pid_style)
    x = state.position_w
    n, dtype, device = x.shape[0], x.dtype, x.device
    if mode == "ff" and weights.shape[1] != window.goals.shape[1] - 1:
        raise ValueError(
            f"fit weights for a horizon of {weights.shape[1]} do not match a "
            f"window of {window.goals.shape[1] - 1} future goals"
        )
    out = torch.empty(n, geometric.OUTPUT_SIZE, dtype=dtype, device=device)
    integral_out = torch.empty(n, INTEGRAL_SIZE, dtype=dtype, device=device)
    offset = ee_offset_b if ee_offset_b is not None else _zeros3(dtype, device)
    _CONTROL.launch(
        n,
        dtype,
        device,
        **state.kernel_args(),
        goals=as_dtype(window.goals, dtype),
        rate=as_dtype(window.rate, dtype),
        weights=weights,
        ff=int(mode == "ff"),
        convert=int(ee_offset_b is not None),
        offset_b=as_dtype(offset, dtype),
        dt=float(dt),
        pid=PID_CODES[pid_style] if mode == "pid" else 0,
        integral=as_dtype(integral, dtype),
        **gain_args(gains, dtype),
        mass=float(mass),
        inertia=as_dtype(inertia, dtype),
        max_thrust=as_dtype(plant.max_thrust, dtype),
        moment_limits=as_dtype(plant.moment_limits, dtype),
        full=geometric.FF_CODES[ff_derivatives],
        out=out,
        integral_out=integral_out,
    )
    return unpack_output(out), integral_out


_ZEROS = {}


def _zeros3(dtype, device) -> torch.Tensor:
    key = (dtype, str(device))
    if key not in _ZEROS:
        _ZEROS[key] = torch.zeros(3, dtype=dtype, device=device)
    return _ZEROS[key]


class GeometricController:
    """Batched geometric controller.

    gains: a GainSet (its `mode` selects the reference information, its `ff_derivatives` what
    w_d and dw_d differentiate, its `pid_style` the integrals of mode 'pid') or, for batched
    tuning, a GainTensors with (N, 3) rows plus `mode` (and `ff_derivatives`, default 'full',
    and `pid_style`, default 'project'). reference_point: 'ee' when the observed reference
    is that of the end-effector (default for a manipulator), 'com' otherwise."""

    step_function = staticmethod(control_step)
    """The control step it runs (tests/oracle swaps in the eager-torch transcription)."""

    def __init__(
        self,
        gains: GainSet | GainTensors,
        vehicle: VehicleParams,
        *,
        mode: str | None = None,
        device=None,
        dtype=torch.float32,
        reference_point: str | None = None,
        horizon: int = HORIZON,
        control_dt: float = CONTROL_DT,
        ff_derivatives: str | None = None,
        pid_style: str | None = None,
    ):
        if isinstance(gains, GainSet):
            self.gain_set = gains
            mode = mode or gains.mode
            ff_derivatives = ff_derivatives or gains.ff_derivatives
            if pid_style and pid_style != gains.pid_style:
                raise ValueError(
                    f"pid_style '{pid_style}' differs from gain set "
                    f"'{gains.name}''s '{gains.pid_style}' (its gains are tuned "
                    "for one style)"
                )
            pid_style = gains.pid_style
            if mode == "pid" and gains.mode != "pid":
                raise ValueError(
                    f"mode 'pid' needs integral gains: gain set '{gains.name}' is "
                    f"a '{gains.mode}' set (use a GC-Opt-*-PID set)"
                )
            why = vehicle_mismatch(gains.vehicle, vehicle)
            if why:
                raise ValueError(f"gain set '{gains.name}' was {why}")
            gains = gain_tensors(gains, device=device, dtype=dtype)
        else:
            self.gain_set = None
            if mode is None:
                raise ValueError("mode is required with GainTensors")
        if mode not in ("ff", "none", "pid"):
            raise ValueError(f"GC mode must be 'ff', 'none' or 'pid', got '{mode}'")
        ff_derivatives = ff_derivatives or "full"
        if ff_derivatives not in FF_DERIVATIVES:
            raise ValueError(
                f"GC ff_derivatives must be one of {FF_DERIVATIVES}, got '{ff_derivatives}'"
            )
        pid_style = pid_style or "project"
        if pid_style not in PID_STYLES:
            raise ValueError(f"GC pid_style must be one of {PID_STYLES}, got '{pid_style}'")
        self.mode = mode
        self.ff_derivatives = ff_derivatives
        self.pid_style = pid_style
        self.gains = gains
        self.vehicle = vehicle
        self.device, self.dtype = device, dtype
        self.control_dt = control_dt
        try:
            point = vehicle.tracked_point(reference_point)  # None: the vehicle's default
        except ValueError as exc:
            raise ValueError(f"reference_point: {exc}") from None
        self.reference_point = point
        kw = dict(device=device, dtype=dtype)
        self.plant = make_plant(vehicle, 1, device=device, dtype=dtype)  # nominal model
        self.mass = float(vehicle.mass)
        self.inertia = torch.tensor(vehicle.inertia, **kw)
        self.ee_offset_b = (
            torch.tensor(vehicle.ee_offset, **kw)
            if point == "ee" and vehicle.is_manipulator
            else None
        )
        self.weights = fit_weights(horizon, control_dt, device=device, dtype=dtype)
        self.integral = None

    def reset(self, mask: torch.Tensor) -> None:
        n = mask.shape[0]
        if self.integral is None or self.integral.shape[0] != n:
            self.integral = torch.zeros(n, INTEGRAL_SIZE, device=mask.device, dtype=self.dtype)
        else:
            self.integral = torch.where(
                mask[:, None], torch.zeros_like(self.integral), self.integral
            )

    def act(self, observation: Observation) -> torch.Tensor:
        return self.evaluate(observation).wrench

    def evaluate(self, observation: Observation) -> GeometricOutput:
        """The whole law output of this control step (act() returns its wrench)."""
        state = observation.state
        n = state.position_w.shape[0]
        if self.integral is None or self.integral.shape[0] != n:
            self.integral = torch.zeros(
                n, INTEGRAL_SIZE, device=state.position_w.device, dtype=self.dtype
            )
        out, self.integral = self.step_function(
            state,
            observation.reference,
            self.integral,
            self.gains,
            self.mass,
            self.inertia,
            self.plant,
            self.weights,
            self.ee_offset_b,
            self.mode,
            self.control_dt,
            ff_derivatives=self.ff_derivatives,
            pid_style=self.pid_style,
        )
        return out
