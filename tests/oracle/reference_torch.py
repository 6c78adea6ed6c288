"""Test oracle: the former eager-torch quad_gc.reference_derivatives (not a production path).

The reference the geometric controller tracks, with the derivatives its law needs.

The law needs p_d, v_d, a_d, j_d (jerk), s_d (snap), psi_d, psi_d', psi_d'' of the COM. Where they
come from is the *reference information* mode (SPEC.md):

* ``ff``: g(t), g'(t) and the horizon g(t + k dt), k = 1..H (the same 11 samples + rate that RL
  sees). The higher derivatives are the least-squares fit of a polynomial of degree
  FIT_DEGREE through the horizon, constrained to pass through g(t) with slope g'(t): a fixed linear
  map of the samples (`fit_weights`), i.e. one small matmul per control step.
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

from quad_sim.rotation import wrap_angle
from quad_sim.tasks import CONTROL_DT, HORIZON, ReferenceWindow, Trajectory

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


def _ee_to_com_samples(goals: torch.Tensor, rate: torch.Tensor, r: torch.Tensor):
    """COM positions of EE goal samples (..., 4) and COM velocity from the EE rate (N, 4)."""
    pos = goals[..., :3] - _yaw_offset(goals[..., 3], r)
    vel = rate[:, :3] - rate[:, 3:4] * _yaw_offset(goals[:, 0, 3], r, 1)
    return pos, vel


def reference_from_window(
    window: ReferenceWindow,
    mode: str,
    ee_offset_b: torch.Tensor | None = None,
    weights: torch.Tensor | None = None,
    dt: float = CONTROL_DT,
) -> FlatReference:
    """COM reference of mode 'ff' (horizon fit) or 'none'/'pid' (g, g' only) from a window.

    ee_offset_b: (3,) EE offset of a manipulator whose window is the EE reference (None or zeros:
    the window is already the COM reference). The mode is a Python constant (no data-dependent
    branch: compiles)."""
    goals, rate = window.goals, window.rate
    if ee_offset_b is not None:
        pos_samples, vel = _ee_to_com_samples(goals, rate, ee_offset_b)
    else:
        pos_samples, vel = goals[..., :3], rate[:, :3]
    yaw, yaw_rate = goals[:, 0, 3], rate[:, 3]
    zeros = torch.zeros_like(vel)
    if mode in ("none", "pid"):
        return FlatReference(
            pos_samples[:, 0], vel, zeros, zeros, zeros, yaw, yaw_rate, torch.zeros_like(yaw)
        )
    if mode != "ff":
        raise ValueError(f"reference mode must be 'ff', 'none' or 'pid', got '{mode}'")
    horizon = goals.shape[1] - 1
    if weights is None:
        weights = fit_weights(horizon, dt, device=goals.device, dtype=goals.dtype)
    tau = torch.arange(1, horizon + 1, device=goals.device, dtype=goals.dtype) * dt
    # Residuals after the known value and slope, (N, H, 4); yaw differences wrapped (a wrapped
    # horizon from a ROS message unwraps the same way).
    dpos = pos_samples[:, 1:] - pos_samples[:, :1] - tau[None, :, None] * vel[:, None]
    dyaw = wrap_angle(goals[:, 1:, 3] - yaw[:, None]) - tau[None] * yaw_rate[:, None]
    resid = torch.cat((dpos, dyaw[..., None]), -1)
    d = torch.einsum("dk,nkc->ndc", weights, resid)  # (N, 3, 4): d2, d3, d4
    return FlatReference(
        pos_samples[:, 0], vel, d[:, 0, :3], d[:, 1, :3], d[:, 2, :3], yaw, yaw_rate, d[:, 0, 3]
    )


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
