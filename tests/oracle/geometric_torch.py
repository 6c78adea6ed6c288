"""Test oracle: the former eager-torch quad_gc.geometric (not a production path).

The geometric SE(3) tracking law (Lee et al. 2010) with a yaw-then-tilt desired attitude
(Welde et al. 2021), pure batched torch: no data-dependent Python branches, so the whole control
step can be wrapped by torch.compile.

Law (N vehicles, COM, world ENU, body FLU; nominal mass m and inertia J):

    e_p = p - p_d,  e_v = v - v_d
    f_d = m (-K_p e_p - K_v e_v - K_i int(e_p) + a_d + g e3)              desired force (world)
    f_T = f_d . R e3                                                      collective thrust
    R_d = Rz(psi_d) T(n),  n = Rz(psi_d)^T f_d / |f_d|                    yaw, then tilt
    T(n) = I + [e3 x n]x + [e3 x n]x^2 / (1 + n_z)                        minimal tilt e3 -> n
    hat(w_d) = R_d^T dR_d/dt,   hat(dw_d) = skew(R_d^T d2R_d/dt2)        (body frame of R_d)
    e_R = 1/2 vee(R_d^T R - R^T R_d),  e_w = w - R^T R_d w_d
    dw_des = -K_R e_R - K_w e_w - K_iR int(e_R) - (hat(w) R^T R_d w_d - R^T R_d dw_d)
    M = J dw_des + w x J w

pid_style 'project': int(e_p) with anti-windup, K_iR = 0; 'authors': int(e_p) and int(e_R)
(+= e_R dt inside the law, before it enters dw_des), neither limited.

R_d and its first two time derivatives are computed together by forward-mode second-order jets
(value, first, second derivative) of every intermediate quantity, so w_d and dw_d are exact
derivatives of the R_d construction. What they differentiate is the desired force's jet
(`FF_DERIVATIVES`):

* ``full`` (default; Lee et al. and the authors' code): the derivatives of f_d *including its
  feedback terms*, from the model-predicted motion of the vehicle:
      a = f_T R e3 / m - g e3,   e_a = a - a_d                  (current thrust along body z)
      df_T = df_d . b3 + f_d . db3,   db3 = R (w x e3)
      j = (df_T b3 + f_T db3) / m,   e_j = j - j_d
      df_d  = m (-K_p e_v - K_v e_a - K_i e_p + j_d)
      d2f_d = m (-K_p e_a - K_v e_j - K_i e_v + s_d)
  (the integral terms only where the anti-windup limit is not active). Along the closed loop
  these are the derivatives of the controller's own R_d(t).
* ``reference``: df_d = m j_d and d2f_d = m s_d, the reference's jerk and snap alone (exact only
  along a perfectly tracked reference; kept as a named option for the ablation).

Singularities are guarded arithmetically (clamps and masks, not branches): the z component of
f_d / m is clamped to >= MIN_THRUST_ACC (faster-than-free-fall descents of the SPEC Lissajous
are infeasible; a downward f_d would flip R_d), |f_d| >= F_EPS and 1 + n_z >= TILT_EPS.

Gain tensors broadcast: shape (3,) for one set, or (N, 3) for one set per vehicle (batched
tuning evaluates several Optuna trials in one rollout).
"""

from dataclasses import dataclass
from typing import NamedTuple

import torch

from quad_sim.rotation import vee
from quad_sim.state import Plant
from quad_sim.vehicles import GRAVITY
from tests.oracle.dynamics_torch import clip_wrench
from tests.oracle.reference_torch import FlatReference

F_EPS = 1e-3
"""Smallest desired-force norm used for the thrust direction (N)."""
TILT_EPS = 1e-3
"""Smallest 1 + n_z in the tilt (desired thrust within ~177 deg of up)."""
MIN_THRUST_ACC = 0.1 * GRAVITY
"""Lower bound of the z component of the desired force per unit mass (m/s^2): keeps the desired
thrust direction in the upper hemisphere (at most ~84 deg of tilt for |f_xy| = m g)."""
INTEGRAL_ACC_LIMIT = 0.5 * GRAVITY
"""Anti-windup: |K_i int(e_p)| per axis is limited to this acceleration (m/s^2)."""
FF_DERIVATIVES = ("full", "reference", "zero")
PID_STYLES = ("project", "authors")
"""What w_d and dw_d differentiate: the desired force with its feedback terms ('full'), the
reference's jerk and snap alone ('reference'), or nothing (w_d = dw_d = 0, 'zero')."""


@dataclass(frozen=True)
class GainTensors:
    """Diagonal gains as tensors, (3,) or (N, 3), columns (x, y, z) with x = y."""

    kp: torch.Tensor
    kv: torch.Tensor
    kR: torch.Tensor
    kw: torch.Tensor
    ki: torch.Tensor
    ki_r: torch.Tensor | None = None


# --- second-order jets: (value, d/dt, d2/dt2) ------------------------------------------------


def _jmul(a, b):
    return (a[0] * b[0], a[1] * b[0] + a[0] * b[1], a[2] * b[0] + 2 * a[1] * b[1] + a[0] * b[2])


def _jadd(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _jsub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _jneg(a):
    return (-a[0], -a[1], -a[2])


def _jdot(a, b):
    """Jet of the dot product of vector jets (..., 3) -> (..., 1)."""
    m = _jmul(a, b)
    return tuple(x.sum(-1, keepdim=True) for x in m)


def _jrecip(x, eps):
    y0 = 1.0 / x[0].clamp(min=eps)
    y1 = -x[1] * y0 * y0
    y2 = -(2 * y1 * x[1] + y0 * x[2]) * y0
    return (y0, y1, y2)


def _jrsqrt(q, eps):
    """Jet of q^(-1/2)."""
    y0 = torch.rsqrt(q[0].clamp(min=eps * eps))
    y0c = y0 * y0 * y0
    y1 = -0.5 * q[1] * y0c
    y2 = -0.5 * q[2] * y0c - 1.5 * q[1] * y0 * y0 * y1
    return (y0, y1, y2)


def desired_attitude(force, yaw):
    """Yaw-then-tilt R_d and its body angular velocity / acceleration.

    force: jet (f, f', f'') of the desired force, each (N, 3); yaw: jet (psi, psi', psi''), (N,).
    Returns R_d (N, 3, 3), w_d (N, 3), dw_d (N, 3) (body frame of R_d)."""
    u = _jmul(force, _jrsqrt(_jdot(force, force), F_EPS))  # unit thrust direction
    psi, dpsi, ddpsi = (x[:, None] for x in yaw)
    cs, sn = torch.cos(psi), torch.sin(psi)
    c = (cs, -sn * dpsi, -cs * dpsi * dpsi - sn * ddpsi)
    s = (sn, cs * dpsi, -sn * dpsi * dpsi + cs * ddpsi)
    ux, uy, uz = (tuple(x[:, i : i + 1] for x in u) for i in range(3))
    a = _jadd(_jmul(c, ux), _jmul(s, uy))  # n = Rz(psi)^T u
    b = _jsub(_jmul(c, uy), _jmul(s, ux))
    w = _jrecip((1 + uz[0], uz[1], uz[2]), TILT_EPS)  # 1 / (1 + n_z)
    aw, bw = _jmul(a, w), _jmul(b, w)
    abw = _jmul(a, bw)
    one = (torch.ones_like(cs), torch.zeros_like(cs), torch.zeros_like(cs))
    t0 = tuple(
        torch.cat(xs, -1) for xs in zip(_jsub(one, _jmul(a, aw)), _jneg(abw), a, strict=True)
    )
    t1 = tuple(
        torch.cat(xs, -1) for xs in zip(_jneg(abw), _jsub(one, _jmul(b, bw)), b, strict=True)
    )
    t2 = tuple(torch.cat(xs, -1) for xs in zip(_jneg(a), _jneg(b), uz, strict=True))
    r0 = _jsub(_jmul(c, t0), _jmul(s, t1))  # rows of Rz(psi) T
    r1 = _jadd(_jmul(s, t0), _jmul(c, t1))
    rot = [torch.stack((r0[k], r1[k], t2[k]), -2) for k in range(3)]
    rt = rot[0].transpose(-1, -2)
    om = rt @ rot[1]
    al = rt @ rot[2]
    omega_d = 0.5 * vee(om - om.transpose(-1, -2))
    domega_d = 0.5 * vee(al - al.transpose(-1, -2))
    return rot[0], omega_d, domega_d


class GeometricOutput(NamedTuple):
    """One evaluation of the law for N vehicles."""

    wrench: torch.Tensor
    """(N, 4) [f_T, Mx, My, Mz] (N, N m, body), clipped to the nominal platform limits."""
    r_d: torch.Tensor
    """(N, 3, 3) desired attitude (body -> world)."""
    e_r: torch.Tensor
    """(N, 3) attitude error (body)."""
    omega_d: torch.Tensor
    """(N, 3) desired angular velocity in the frame of R_d, rad/s."""
    domega_d: torch.Tensor
    """(N, 3) its time derivative, rad/s^2."""
    integral_r: torch.Tensor
    """(N, 3) int(e_R) dt after this step, rad s."""


def _force_derivatives(
    rotation_wb,
    omega_b,
    force,
    thrust,
    e_p,
    e_v,
    ref: FlatReference,
    integral_active,
    gains: GainTensors,
    mass: float,
    plant: Plant,
    ff_derivatives: str,
):
    """(df_d, d2f_d) (N, 3) each: the first two time derivatives of the desired force."""
    if ff_derivatives in ("reference", "zero"):  # 'zero' discards them (geometric_law)
        return mass * ref.jerk, mass * ref.snap
    b3 = rotation_wb[:, :, 2]
    w = omega_b
    db3 = (
        rotation_wb @ torch.stack((w[:, 1], -w[:, 0], torch.zeros_like(w[:, 0])), -1)[..., None]
    )[..., 0]  # R (w x e3)
    f_t = torch.minimum(thrust.clamp(min=0.0), plant.max_thrust)
    unsaturated = ((thrust >= 0) & (thrust <= plant.max_thrust)).to(thrust.dtype)
    g = torch.zeros_like(b3)
    g[:, 2] = GRAVITY
    e_a = f_t * b3 / mass - g - ref.acceleration
    ki = gains.ki * integral_active
    df = mass * (ref.jerk - gains.kp * e_v - gains.kv * e_a - ki * e_p)
    df_t = ((df * b3).sum(-1, keepdim=True) + (force * db3).sum(-1, keepdim=True)) * unsaturated
    e_j = (df_t * b3 + f_t * db3) / mass - ref.jerk
    d2f = mass * (ref.snap - gains.kp * e_a - gains.kv * e_j - ki * e_v)
    return df, d2f


def geometric_law(
    rotation_wb,
    position_w,
    velocity_w,
    omega_b,
    ref: FlatReference,
    integral: torch.Tensor,
    gains: GainTensors,
    mass: float,
    inertia: torch.Tensor,
    plant: Plant,
    ff_derivatives: str = "full",
    integral_r=None,
    pid_style: str = "project",
    dt: float = 0.02,
) -> GeometricOutput:
    """The law above for N vehicles (COM state, world frame; omega_b body). integral: (N, 3)
    int(e_p) dt (zeros if unused); integral_r: (N, 3) int(e_R) dt before this step (None:
    zeros). The wrench is clipped to the nominal platform limits of `plant`
    (quad_sim.dynamics.clip_wrench). ff_derivatives is a Python constant (compiles)."""
    if ff_derivatives not in FF_DERIVATIVES:
        raise ValueError(f"ff_derivatives must be one of {FF_DERIVATIVES}, got '{ff_derivatives}'")
    if pid_style not in PID_STYLES:
        raise ValueError(f"pid_style must be one of {PID_STYLES}, got '{pid_style}'")
    authors = pid_style == "authors"
    e3 = torch.zeros_like(position_w)
    e3[:, 2] = GRAVITY
    e_p = position_w - ref.position
    e_v = velocity_w - ref.velocity
    i_raw = gains.ki * integral
    i_acc = i_raw if authors else i_raw.clamp(-INTEGRAL_ACC_LIMIT, INTEGRAL_ACC_LIMIT)
    acc = ref.acceleration + e3 - gains.kp * e_p - gains.kv * e_v - i_acc
    # Upper hemisphere only: a desired vertical acceleration below MIN_THRUST_ACC - g = -0.9 g
    # is infeasible with thrust >= 0 and would flip R_d upside down; where clamped, the
    # derivatives of f_z are dropped.
    low = acc[:, 2:3] < MIN_THRUST_ACC
    acc = torch.cat((acc[:, :2], acc[:, 2:3].clamp(min=MIN_THRUST_ACC)), -1)
    ones = torch.ones_like(acc[:, :2])
    keep = torch.cat((ones, (~low).to(acc.dtype)), -1)
    f_d = mass * acc
    thrust = (f_d * rotation_wb[:, :, 2]).sum(-1, keepdim=True)
    integral_active = ((i_raw.abs() < INTEGRAL_ACC_LIMIT) | authors).to(acc.dtype)
    df, d2f = _force_derivatives(
        rotation_wb,
        omega_b,
        f_d,
        thrust,
        e_p,
        e_v,
        ref,
        integral_active,
        gains,
        mass,
        plant,
        ff_derivatives,
    )
    r_d, omega_d, domega_d = desired_attitude(
        (f_d, df * keep, d2f * keep), (ref.yaw, ref.yaw_rate, ref.yaw_acc)
    )
    if ff_derivatives == "zero":
        omega_d, domega_d = torch.zeros_like(omega_d), torch.zeros_like(domega_d)
    rt_rd = rotation_wb.transpose(-1, -2) @ r_d
    err = rt_rd.transpose(-1, -2) - rt_rd  # R_d^T R - R^T R_d
    e_r = 0.5 * vee(err)
    omega_ref = (rt_rd @ omega_d[..., None]).squeeze(-1)
    domega_ref = (rt_rd @ domega_d[..., None]).squeeze(-1)
    e_w = omega_b - omega_ref
    dw = -gains.kR * e_r - gains.kw * e_w - torch.linalg.cross(omega_b, omega_ref) + domega_ref
    i_r = torch.zeros_like(e_r) if integral_r is None else integral_r
    if authors:
        i_r = i_r + e_r * dt
        dw = dw - gains.ki_r * i_r
    moment = inertia * dw + torch.linalg.cross(omega_b, inertia * omega_b)
    wrench = clip_wrench(plant, torch.cat((thrust, moment), -1))
    return GeometricOutput(wrench, r_d, e_r, omega_d, domega_d, i_r)


def update_integral(
    integral: torch.Tensor,
    position_error: torch.Tensor,
    ki: torch.Tensor,
    dt: float,
    limited: bool = True,
) -> torch.Tensor:
    """int(e_p) += e_p dt, limited so that |K_i int| <= INTEGRAL_ACC_LIMIT (anti-windup) unless
    `limited` is False (the authors' PID)."""
    new = integral + position_error * dt
    if not limited:
        return new
    limit = INTEGRAL_ACC_LIMIT / ki.clamp(min=1e-6)
    return torch.maximum(torch.minimum(new, limit), -limit)
