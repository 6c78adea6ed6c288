"""Test oracle: the former eager-torch quad_gc.controller (not a production path).

GeometricController: the batched GC behind the shared Controller interface
(quad_sim.control_interface): `reset(mask)`, `act(observation) -> wrench (N, 4)`.

It holds constants (gains as tensors, the NOMINAL vehicle model: mass, inertia, limits — never
the randomised plant) and its per-vehicle memory (the position-error integral of mode 'pid').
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


class GeometricController(quad_gc.controller.GeometricController):
    """The production controller's bookkeeping (options, checks, integrator memory) around the
    eager-torch control step above: only the numerics differ from the kernels."""

    step_function = staticmethod(control_step)
