"""The geometric SE(3) tracking law (Lee et al. 2010) with a yaw-then-tilt desired attitude
(Welde et al. 2021), as Warp functions (quad_gc.gc_kernels): one thread per vehicle, float32 or
float64, CPU or CUDA (quad_sim.warp_core). quad_gc.controller fuses them with the reference fit
into one control-step kernel; tests/oracle/geometric_torch.py is the eager-torch oracle they are
checked against.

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

Mode 'pid' has two integral styles (`PID_STYLES`; K_i = K_iR = 0 in the other modes):

* ``project`` (default): only the position integral, with anti-windup: int(e_p) is limited so
  that |K_i int(e_p)| <= INTEGRAL_ACC_LIMIT per axis (update_integral), and K_i int(e_p) is
  clipped to it in f_d; K_iR = 0.
* ``authors`` (the authors' released code): the position integral and the attitude integral
  int(e_R) dt, both from t = 0 and neither limited. int(e_R) += e_R dt is updated inside the law
  (e_R needs this step's R_d) before it enters dw_des, as int(e_p) += e_p dt is before f_d.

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
  (the integral terms only where the anti-windup limit is not active; always in 'authors').
  Along the closed loop these are the derivatives of the controller's own R_d(t).
* ``reference``: df_d = m j_d and d2f_d = m s_d, the reference's jerk and snap alone (exact only
  along a perfectly tracked reference; kept as a named option for the ablation).
* ``zero``: w_d = dw_d = 0 (R_d itself unchanged): what the authors' text says their GC-None
  uses. With reference information None the project's default ('full') instead derives w_d and
  dw_d from the feedback terms with a_d = j_d = s_d = 0 (and psi_d' from g').

Singularities are guarded arithmetically (clamps and masks): the z component of
f_d / m is clamped to >= MIN_THRUST_ACC (faster-than-free-fall descents of the SPEC Lissajous
are infeasible; a downward f_d would flip R_d), |f_d| >= F_EPS and 1 + n_z >= TILT_EPS.

Gain tensors broadcast: shape (3,) for one set, or (N, 3) for one set per vehicle (batched
tuning evaluates several Optuna trials in one rollout).
"""

from dataclasses import dataclass
from typing import NamedTuple

import torch

from quad_gc.reference_derivatives import FlatReference, pack_flat
from quad_sim.state import Plant
from quad_sim.tasks import CONTROL_DT
from quad_sim.vehicles import GRAVITY
from quad_sim.warp_core import Kernel

F_EPS = 1e-3
"""Smallest desired-force norm used for the thrust direction (N)."""
TILT_EPS = 1e-3
"""Smallest 1 + n_z in the tilt (desired thrust within ~177 deg of up)."""
MIN_THRUST_ACC = 0.1 * GRAVITY
"""Lower bound of the z component of the desired force per unit mass (m/s^2): keeps the desired
thrust direction in the upper hemisphere (at most ~84 deg of tilt for |f_xy| = m g)."""
INTEGRAL_ACC_LIMIT = 0.5 * GRAVITY
"""Anti-windup: |K_i int(e_p)| per axis is limited to this acceleration (m/s^2)."""
F_EPS_SQ = F_EPS * F_EPS
PID_STYLES = ("project", "authors")
"""Integral style of mode 'pid': the project's (position integral with anti-windup) or the
authors' (position and attitude integrals, no anti-windup)."""
FF_DERIVATIVES = ("full", "reference", "zero")
"""What w_d and dw_d differentiate: the desired force with its feedback terms ('full'), the
reference's jerk and snap alone ('reference'), or nothing (w_d = dw_d = 0, 'zero')."""
FF_CODES = {"reference": 0, "full": 1, "zero": 2}
"""FF_DERIVATIVES as the kernels' integer argument `full`."""


@dataclass(frozen=True)
class GainTensors:
    """Diagonal gains as tensors, (3,) or (N, 3), columns (x, y, z) with x = y."""

    kp: torch.Tensor
    kv: torch.Tensor
    kR: torch.Tensor
    kw: torch.Tensor
    ki: torch.Tensor
    """Position-integral gain, 1/s^3."""
    ki_r: torch.Tensor | None = None
    """Attitude-integral gain, 1/s^3 (angular acceleration per rad s of int(e_R)); None = 0."""


def _kernels():
    from quad_gc import gc_kernels

    return gc_kernels


_LAW = Kernel(lambda: _kernels().law_kernel)
_ATTITUDE = Kernel(lambda: _kernels().attitude_kernel)
_INTEGRAL = Kernel(lambda: _kernels().integral_kernel)

OUTPUT_SIZE = 25
"""Columns of the packed law output: wrench (4), R_d (9), e_R, w_d, dw_d, int(e_R) (3 each)."""


def desired_attitude(force, yaw):
    """Yaw-then-tilt R_d and its body angular velocity / acceleration.

    force: jet (f, f', f'') of the desired force, each (N, 3); yaw: jet (psi, psi', psi''), (N,).
    Returns R_d (N, 3, 3), w_d (N, 3), dw_d (N, 3) (body frame of R_d)."""
    f0 = force[0]
    n, dtype = f0.shape[0], f0.dtype
    out = torch.empty(n, 15, dtype=dtype, device=f0.device)
    (f0, f1, f2), (psi, dpsi, ddpsi) = (x.to(dtype) for x in force), (y.to(dtype) for y in yaw)
    _ATTITUDE.launch(
        n, dtype, f0.device, f0=f0, f1=f1, f2=f2, psi=psi, dpsi=dpsi, ddpsi=ddpsi, out=out
    )
    return out[:, :9].unflatten(1, (3, 3)), out[:, 9:12], out[:, 12:15]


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
    """(N, 3) int(e_R) dt after this step, rad s (body); unchanged unless pid_style 'authors'."""


def gain_rows(t: torch.Tensor, dtype=None) -> torch.Tensor:
    """A gain tensor (3,) or (N, 3) as the kernels' (1 or N, 3) array (in dtype if given)."""
    t = t if t.dim() == 2 else t.unsqueeze(0)
    return t if dtype is None or t.dtype == dtype else t.to(dtype)


def unpack_output(out: torch.Tensor) -> GeometricOutput:
    """GeometricOutput views of a packed (N, OUTPUT_SIZE) law output."""
    return GeometricOutput(
        out[:, 0:4],
        out[:, 4:13].unflatten(1, (3, 3)),
        out[:, 13:16],
        out[:, 16:19],
        out[:, 19:22],
        out[:, 22:25],
    )


def check_pid_style(pid_style: str) -> None:
    if pid_style not in PID_STYLES:
        raise ValueError(f"pid_style must be one of {PID_STYLES}, got '{pid_style}'")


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
    integral_r: torch.Tensor | None = None,
    pid_style: str = "project",
    dt: float = CONTROL_DT,
) -> GeometricOutput:
    """The law above for N vehicles (COM state, world frame; omega_b body). integral: (N, 3)
    int(e_p) dt (m s; zeros if unused); integral_r: (N, 3) int(e_R) dt before this step (rad s,
    body; None = zeros), advanced by e_R dt (s) in the authors' pid_style. The wrench is
    clipped to the nominal platform limits of `plant` (quad_sim.dynamics.clip_wrench)."""
    if ff_derivatives not in FF_DERIVATIVES:
        raise ValueError(f"ff_derivatives must be one of {FF_DERIVATIVES}, got '{ff_derivatives}'")
    check_pid_style(pid_style)
    n, dtype, device = position_w.shape[0], position_w.dtype, position_w.device
    out = torch.empty(n, OUTPUT_SIZE, dtype=dtype, device=device)
    integral_r = torch.zeros_like(integral) if integral_r is None else integral_r
    _LAW.launch(
        n,
        dtype,
        device,
        rotation=rotation_wb,
        position=position_w,
        velocity=velocity_w,
        omega=omega_b,
        flat=pack_flat(ref).to(dtype),
        integral=integral.to(dtype),
        integral_r=integral_r.to(dtype),
        **gain_args(gains, dtype),
        mass=float(mass),
        inertia=inertia.to(dtype),
        max_thrust=plant.max_thrust.to(dtype),
        moment_limits=plant.moment_limits.to(dtype),
        full=FF_CODES[ff_derivatives],
        dt=float(dt),
        authors=int(pid_style == "authors"),
        out=out,
    )
    return unpack_output(out)


def law_gains(gains: GainTensors) -> tuple:
    """(kp, kv, kR, kw, ki, ki_r) of a GainTensors, ki_r zeros when None."""
    ki_r = gains.ki_r if gains.ki_r is not None else torch.zeros_like(gains.ki)
    return gains.kp, gains.kv, gains.kR, gains.kw, gains.ki, ki_r


def gain_args(gains: GainTensors, dtype) -> dict:
    """The gains as the kernels' named (1 or N, 3) arguments kp, kv, k_r, kw, ki, ki_r."""
    return dict(
        zip(
            ("kp", "kv", "k_r", "kw", "ki", "ki_r"),
            (gain_rows(k, dtype) for k in law_gains(gains)),
            strict=True,
        )
    )


def update_integral(
    integral: torch.Tensor,
    position_error: torch.Tensor,
    ki: torch.Tensor,
    dt: float,
    limited: bool = True,
) -> torch.Tensor:
    """int(e_p) += e_p dt (m s), limited so that |K_i int| <= INTEGRAL_ACC_LIMIT (anti-windup)
    unless `limited` is False (the authors' PID)."""
    dtype = integral.dtype
    out = torch.empty_like(integral)
    _INTEGRAL.launch(
        integral.shape[0],
        dtype,
        integral.device,
        integral=integral,
        e_p=position_error.to(dtype),
        ki=gain_rows(ki, dtype),
        dt=float(dt),
        limited=int(limited),
        out=out,
    )
    return out
