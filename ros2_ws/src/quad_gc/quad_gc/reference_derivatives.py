"""The reference the geometric controller tracks, with the derivatives its law needs.

The law needs p_d, v_d, a_d, j_d (jerk), s_d (snap), psi_d, psi_d', psi_d'' of the COM. Where they
come from is the *reference information* mode (SPEC.md):

* ``ff``: g(t), g'(t) and the horizon g(t + k dt), k = 1..H (the same 11 samples + rate that RL
  sees). The higher derivatives are the least-squares fit of a polynomial of degree
  FIT_DEGREE through the horizon, constrained to pass through g(t) with slope g'(t): a fixed linear
  map of the samples (`fit_weights`), applied per vehicle by the Warp function
  `window_reference` (quad_gc.gc_kernels; also fused into the control-step kernel of
  quad_gc.controller).
* ``none`` / ``pid``: only g(t) and g'(t); a_d, j_d, s_d and psi_d'' are zero.
* analytic (tests): all derivatives from the Trajectory in closed form.

Aerial manipulator: the reference is that of the end-effector (EE) at body offset r. The GC
controls the COM, so it converts with the *desired yaw-only* rotation:
    p_com,d(t) = p_ee,d(t) - Rz(psi_d(t)) r.
In ``ff`` each horizon sample is converted first and the fit is made on the COM samples, so the
derivatives are consistent by construction; v_com,d = v_ee,d - psi_d' dRz/dpsi r exactly. The
analytic path differentiates the same expression (Faa di Bruno up to the 4th order). The tilt of
the vehicle is ignored in the conversion: at tilt theta the EE sits |r| (1 - cos theta) closer to
the COM axis and |r| sin theta off in height (r = 0.16 m: 8 mm / 48 mm at 0.3 rad). That residual
is what the tuned gains and the EE objective see.
"""

import math
from dataclasses import dataclass
from functools import lru_cache

import torch

from quad_sim.tasks import CONTROL_DT, HORIZON, ReferenceWindow, Trajectory
from quad_sim.warp_core import Kernel

FIT_DEGREE = 5
"""Degree of the local polynomial fit of the horizon. Measured on 1000 SPEC Lissajous references
(median |error| of the snap estimate, m/s^4; float64 / float32): degree 4: 0.19 / 0.21,
5: 0.011 / 0.32, 6: 5e-4 / 1.5, 7: 1e-5 / 5.7. Above degree 5 the float32 rounding of the
samples (~1e-7 relative) dominates, so 5 is the default (tests/quad_gc states the tolerances)."""


@dataclass(frozen=True)
class FlatReference:
    """COM reference of N vehicles with derivatives (world frame, SI)."""

    position: torch.Tensor
    """(N, 3) p_d, m."""
    velocity: torch.Tensor
    """(N, 3) v_d, m/s."""
    acceleration: torch.Tensor
    """(N, 3) a_d, m/s^2."""
    jerk: torch.Tensor
    """(N, 3) m/s^3."""
    snap: torch.Tensor
    """(N, 3) m/s^4."""
    yaw: torch.Tensor
    """(N,) psi_d, rad."""
    yaw_rate: torch.Tensor
    """(N,) psi_d', rad/s."""
    yaw_acc: torch.Tensor
    """(N,) psi_d'', rad/s^2."""


@lru_cache(maxsize=16)
def _fit_weights64(horizon: int, dt: float, degree: int) -> torch.Tensor:
    tau = torch.arange(1, horizon + 1, dtype=torch.float64) * dt
    powers = torch.arange(2, degree + 1, dtype=torch.float64)
    vander = tau[:, None] ** powers[None, :]  # (H, degree-1)
    coeffs = torch.linalg.pinv(vander)  # (degree-1, H)
    fact = torch.tensor([math.factorial(n) for n in range(2, 5)], dtype=torch.float64)
    return coeffs[:3] * fact[:, None]  # rows: d2, d3, d4 at tau=0


def fit_weights(
    horizon: int = HORIZON,
    dt: float = CONTROL_DT,
    degree: int = FIT_DEGREE,
    device=None,
    dtype=torch.float32,
) -> torch.Tensor:
    """(3, H) map from residuals y(t + k dt) - y(t) - y'(t) k dt (k = 1..H) to the 2nd, 3rd and
    4th derivative at t of the least-squares polynomial of `degree` (>= 4)."""
    if degree < 4 or degree > horizon + 1:
        raise ValueError(f"fit degree must be in [4, {horizon + 1}], got {degree}")
    return _fit_weights64(horizon, float(dt), degree).to(device=device, dtype=dtype)


def _yaw_offset(yaw: torch.Tensor, r: torch.Tensor, quarter_turns: int = 0) -> torch.Tensor:
    """Rz(yaw + k pi/2) applied to the horizontal part of r (3,), shape (..., 3); for k = 0 the
    vertical part of r is kept (k > 0: derivatives, vertical part constant -> 0)."""
    a = yaw + quarter_turns * (math.pi / 2)
    c, s = torch.cos(a), torch.sin(a)
    z = r[2].expand_as(c) if quarter_turns == 0 else torch.zeros_like(c)
    return torch.stack((c * r[0] - s * r[1], s * r[0] + c * r[1], z), -1)


MODE_CODES = {"ff": 0, "none": 1, "pid": 2}
"""Reference information mode as the kernels' integer argument."""
FLAT_SIZE = 18
"""Columns of a packed FlatReference: p, v, a, j, s (3 each), psi, psi', psi''."""


def _reference_kernel():
    from quad_gc import gc_kernels

    return gc_kernels.reference_kernel


_REFERENCE = Kernel(_reference_kernel)


def pack_flat(ref: FlatReference) -> torch.Tensor:
    """(N, 18) packed FlatReference (the kernels' layout)."""
    return torch.cat(
        (
            ref.position,
            ref.velocity,
            ref.acceleration,
            ref.jerk,
            ref.snap,
            ref.yaw[:, None],
            ref.yaw_rate[:, None],
            ref.yaw_acc[:, None],
        ),
        1,
    )


def unpack_flat(flat: torch.Tensor) -> FlatReference:
    """FlatReference views of a packed (N, 18) tensor."""
    return FlatReference(
        flat[:, 0:3],
        flat[:, 3:6],
        flat[:, 6:9],
        flat[:, 9:12],
        flat[:, 12:15],
        flat[:, 15],
        flat[:, 16],
        flat[:, 17],
    )


def reference_from_window(
    window: ReferenceWindow,
    mode: str,
    ee_offset_b: torch.Tensor | None = None,
    weights: torch.Tensor | None = None,
    dt: float = CONTROL_DT,
) -> FlatReference:
    """COM reference of mode 'ff' (horizon fit) or 'none'/'pid' (g, g' only) from a window.

    ee_offset_b: (3,) EE offset of a manipulator whose window is the EE reference (None: the
    window is already the COM reference)."""
    if mode not in MODE_CODES:
        raise ValueError(f"reference mode must be 'ff', 'none' or 'pid', got '{mode}'")
    goals = window.goals
    n, dtype, device = goals.shape[0], goals.dtype, goals.device
    horizon = goals.shape[1] - 1
    if mode != "ff":
        weights = torch.zeros(3, max(horizon, 1), dtype=dtype, device=device)
    elif weights is None:
        weights = fit_weights(horizon, dt, device=device, dtype=dtype)
    offset = (
        torch.zeros(3, dtype=dtype, device=device) if ee_offset_b is None else ee_offset_b.to(dtype)
    )
    out = torch.empty(n, FLAT_SIZE, dtype=dtype, device=device)
    _REFERENCE.launch(
        n,
        dtype,
        device,
        goals=goals,
        rate=window.rate.to(dtype),
        weights=weights.to(dtype),
        ff=int(mode == "ff"),
        convert=int(ee_offset_b is not None),
        offset_b=offset,
        dt=float(dt),
        out=out,
    )
    return unpack_flat(out)


def reference_from_trajectory(
    trajectory: Trajectory, t: torch.Tensor | float, ee_offset_b: torch.Tensor | None = None
) -> FlatReference:
    """Analytic COM reference (all derivatives in closed form) at times t (tests, checks)."""
    g = trajectory.derivatives(t, 4)  # (N, 5, 4)
    p = [g[:, n, :3] for n in range(5)]
    y0, y1, y2, y3, y4 = (g[:, n, 3] for n in range(5))
    if ee_offset_b is not None:
        e = [_yaw_offset(y0, ee_offset_b, k) for k in range(5)]
        a1, a2, a3, a4 = (x[:, None] for x in (y1, y2, y3, y4))
        chain = [
            e[0],
            e[1] * a1,
            e[2] * a1**2 + e[1] * a2,
            e[3] * a1**3 + 3 * e[2] * a1 * a2 + e[1] * a3,
            e[4] * a1**4 + 6 * e[3] * a1**2 * a2 + e[2] * (3 * a2**2 + 4 * a1 * a3) + e[1] * a4,
        ]
        p = [pn - cn for pn, cn in zip(p, chain, strict=True)]
    return FlatReference(p[0], p[1], p[2], p[3], p[4], y0, y1, y2)
