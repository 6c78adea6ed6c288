"""Test oracle: the former eager-torch quad_gc.controller (not a production path).

GeometricController: the batched GC behind the shared Controller interface
(quad_sim.control_interface): `reset(mask)`, `act(observation) -> wrench (N, 4)`.

It holds constants (gains as tensors, the NOMINAL vehicle model: mass, inertia, limits — never
the randomised plant) and its per-vehicle memory (mode 'pid': int(e_p) dt and, in the authors'
pid_style, int(e_R) dt, as (N, 6)).
One control step is the pure function `control_step`."""

from collections.abc import Sequence

import torch

import quad_gc.controller
from quad_gc.gains import GainSet
from tests.oracle.geometric_torch import (
    GainTensors,
    geometric_law,
    update_integral,
)
from tests.oracle.reference_torch import (
    reference_from_window,
)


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
    analytic=None,
    ff_derivatives: str = "full",
    pid_style: str = "project",
):
    """One control step (pure): (GeometricOutput, new integral (N, 6) = [int(e_p), int(e_R)]).

    mode, ff_derivatives, pid_style and ee handling are Python constants; analytic: optional
    FlatReference that replaces the one estimated from the window (tests)."""
    ref = (
        analytic
        if analytic is not None
        else reference_from_window(window, mode, ee_offset_b, weights, dt)
    )
    style = pid_style if mode == "pid" else "project"
    position_int, attitude_int = integral[:, :3], integral[:, 3:]
    if mode == "pid":
        position_int = update_integral(
            position_int, state.position_w - ref.position, gains.ki, dt, limited=style == "project"
        )
    if gains.ki_r is None:
        gains = GainTensors(
            gains.kp, gains.kv, gains.kR, gains.kw, gains.ki, torch.zeros_like(gains.ki)
        )
    out = geometric_law(
        state.rotation_wb,
        state.position_w,
        state.velocity_w,
        state.omega_b,
        ref,
        position_int,
        gains,
        mass,
        inertia,
        plant,
        ff_derivatives,
        attitude_int,
        style,
        dt,
    )
    return out, torch.cat((position_int, out.integral_r), -1)


class GeometricController(quad_gc.controller.GeometricController):
    """The production controller's bookkeeping (options, checks, integrator memory) around the
    eager-torch control step above: only the numerics differ from the kernels."""

    step_function = staticmethod(control_step)
