"""The geometric SE(3) tracking law (Lee et al. 2010) with a yaw-then-tilt desired attitude
(Welde et al. 2021), as Warp functions: one thread per vehicle, float32 or float64, CPU or CUDA
(quad_sim.warp_core). quad_gc.controller fuses them with the reference fit into one control-step
kernel; tests/oracle/geometric_torch.py is the eager-torch oracle they are checked against.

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
from typing import Any, NamedTuple

import torch

from quad_gc.reference_derivatives import FlatReference, pack_flat
from quad_sim.dynamics import kernel_parts as dynamics_parts
from quad_sim.state import Plant
from quad_sim.tasks import CONTROL_DT
from quad_sim.vehicles import GRAVITY
from quad_sim.warp_core import KernelModule, array_type, funcs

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


# --- second-order jets (value, d/dt, d2/dt2) of scalars, as 3-vectors -----------------------

def _build(wp):
    f = funcs(wp)
    vec3_at, mat3_at = f["vec3_at"], f["mat3_at"]
    clip = dynamics_parts(wp)["clip_func"]

    @wp.func
    def jmul(a: Any, b: Any):
        """Jet of a product: (a b, a' b + a b', a'' b + 2 a' b' + a b'')."""
        return wp.vector(a[0] * b[0], a[1] * b[0] + a[0] * b[1],
                         a[2] * b[0] + type(a[0])(2.0) * a[1] * b[1] + a[0] * b[2])

    @wp.func
    def jrecip(x: Any, eps: Any):
        """Jet of 1 / max(x, eps)."""
        y0 = type(eps)(1.0) / wp.max(x[0], eps)
        y1 = -x[1] * y0 * y0
        y2 = -(type(eps)(2.0) * y1 * x[1] + y0 * x[2]) * y0
        return wp.vector(y0, y1, y2)

    @wp.func
    def jrsqrt(q: Any, eps_sq: Any):
        """Jet of max(q, eps^2)^(-1/2)."""
        y0 = type(eps_sq)(1.0) / wp.sqrt(wp.max(q[0], eps_sq))
        y0c = y0 * y0 * y0
        half = type(eps_sq)(0.5)
        y1 = -half * q[1] * y0c
        y2 = -half * q[2] * y0c - type(eps_sq)(1.5) * q[1] * y0 * y0 * y1
        return wp.vector(y0, y1, y2)

    @wp.func
    def component(f0: Any, f1: Any, f2: Any, k: int):
        """Jet of component k of a vector jet (f, f', f'')."""
        return wp.vector(f0[k], f1[k], f2[k])

    @wp.func
    def jrow(x: Any, y: Any, z: Any, order: int):
        """Row vector of derivative `order` from three scalar jets."""
        return wp.vector(x[order], y[order], z[order])

    @wp.func
    def vee_skew(m: Any):
        """vee(m - m^T) / 2."""
        h = type(m[0, 0])(0.5)
        return wp.vector(h * (m[2, 1] - m[1, 2]), h * (m[0, 2] - m[2, 0]),
                         h * (m[1, 0] - m[0, 1]))

    @wp.func
    def desired_attitude(f0: Any, f1: Any, f2: Any, psi: Any, dpsi: Any, ddpsi: Any):
        """Yaw-then-tilt R_d of the desired force jet (f0, f1, f2) (N, N/s, N/s^2, world) and
        yaw jet (rad, rad/s, rad/s^2), with w_d and dw_d in the frame of R_d (rad/s, rad/s^2)."""
        one = type(psi)(1.0)
        zero = type(psi)(0.0)
        q = wp.vector(zero, zero, zero)
        for k in range(3):
            fk = component(f0, f1, f2, k)
            q = q + jmul(fk, fk)
        y = jrsqrt(q, type(psi)(F_EPS_SQ))
        ux = jmul(component(f0, f1, f2, 0), y)                     # unit thrust direction
        uy = jmul(component(f0, f1, f2, 1), y)
        uz = jmul(component(f0, f1, f2, 2), y)
        cs = wp.cos(psi)
        sn = wp.sin(psi)
        c = wp.vector(cs, -sn * dpsi, -cs * dpsi * dpsi - sn * ddpsi)
        s = wp.vector(sn, cs * dpsi, -sn * dpsi * dpsi + cs * ddpsi)
        a = jmul(c, ux) + jmul(s, uy)                               # n = Rz(psi)^T u
        b = jmul(c, uy) - jmul(s, ux)
        w = jrecip(wp.vector(one + uz[0], uz[1], uz[2]), type(psi)(TILT_EPS))
        aw = jmul(a, w)
        bw = jmul(b, w)
        abw = jmul(a, bw)
        e = wp.vector(one, zero, zero)
        t00 = e - jmul(a, aw)                                       # T(n), rows t0, t1, t2
        t01 = -abw
        t02 = a
        t10 = -abw
        t11 = e - jmul(b, bw)
        t12 = b
        r00 = jmul(c, t00) - jmul(s, t10)                           # rows of Rz(psi) T
        r01 = jmul(c, t01) - jmul(s, t11)
        r02 = jmul(c, t02) - jmul(s, t12)
        r10 = jmul(s, t00) + jmul(c, t10)
        r11 = jmul(s, t01) + jmul(c, t11)
        r12 = jmul(s, t02) + jmul(c, t12)
        rot0 = wp.matrix_from_rows(jrow(r00, r01, r02, 0), jrow(r10, r11, r12, 0),
                                   wp.vector(-a[0], -b[0], uz[0]))
        rot1 = wp.matrix_from_rows(jrow(r00, r01, r02, 1), jrow(r10, r11, r12, 1),
                                   wp.vector(-a[1], -b[1], uz[1]))
        rot2 = wp.matrix_from_rows(jrow(r00, r01, r02, 2), jrow(r10, r11, r12, 2),
                                   wp.vector(-a[2], -b[2], uz[2]))
        rt = wp.transpose(rot0)
        return rot0, vee_skew(rt @ rot1), vee_skew(rt @ rot2)

    @wp.func
    def update_integral(integral: Any, e_p: Any, ki: Any, dt: Any, limited: int):
        """int(e_p) += e_p dt (m s, world); where limited != 0 (the project's PID) limited so
        that |K_i int| <= INTEGRAL_ACC_LIMIT (anti-windup)."""
        out = integral + e_p * dt
        if limited != 0:
            for k in range(3):
                limit = type(dt)(INTEGRAL_ACC_LIMIT) / wp.max(ki[k], type(dt)(1e-6))
                out[k] = wp.max(wp.min(out[k], limit), -limit)
        return out

    @wp.func
    def law(rot: Any, p: Any, v: Any, om: Any, p_d: Any, v_d: Any, a_d: Any, j_d: Any,
            s_d: Any, psi: Any, dpsi: Any, ddpsi: Any, integral: Any, integral_r: Any, kp: Any,
            kv: Any, k_r: Any, kw: Any, ki: Any, ki_r: Any, mass: Any, inertia: Any,
            max_thrust: Any, moment_limits: Any, full: int, dt: Any, authors: int):
        """The law of the module docstring for one vehicle: (thrust N, moment N m, R_d, e_R,
        w_d, dw_d, int(e_R) after this step). integral: int(e_p) (m s, world), integral_r:
        int(e_R) before this step (rad s, body); authors != 0: the authors' PID (no limits,
        attitude integral updated with this step's e_R dt), else the project's."""
        zero = type(mass)(0.0)
        one = type(mass)(1.0)
        lim = type(mass)(INTEGRAL_ACC_LIMIT)
        g = wp.vector(zero, zero, type(mass)(GRAVITY))
        e_p = p - p_d
        e_v = v - v_d
        i_raw = wp.cw_mul(ki, integral)
        i_acc = i_raw
        if authors == 0:                            # the project's anti-windup
            i_acc = wp.vector(wp.clamp(i_raw[0], -lim, lim), wp.clamp(i_raw[1], -lim, lim),
                              wp.clamp(i_raw[2], -lim, lim))
        acc = a_d + g - wp.cw_mul(kp, e_p) - wp.cw_mul(kv, e_v) - i_acc
        keep_z = one
        if acc[2] < type(mass)(MIN_THRUST_ACC):     # upper hemisphere only (module docstring)
            keep_z = zero
            acc = wp.vector(acc[0], acc[1], type(mass)(MIN_THRUST_ACC))
        f_d = mass * acc
        b3 = wp.vector(rot[0, 2], rot[1, 2], rot[2, 2])
        thrust = wp.dot(f_d, b3)
        df = mass * j_d
        d2f = mass * s_d
        if full == 1:
            active = wp.vector(zero, zero, zero)
            for k in range(3):
                if wp.abs(i_raw[k]) < lim or authors != 0:
                    active[k] = one
            ki_on = wp.cw_mul(ki, active)
            db3 = rot @ wp.vector(om[1], -om[0], zero)               # R (w x e3)
            f_t = wp.min(wp.max(thrust, zero), max_thrust)
            unsaturated = zero
            if thrust >= zero and thrust <= max_thrust:
                unsaturated = one
            e_a = f_t * b3 / mass - g - a_d
            df = mass * (j_d - wp.cw_mul(kp, e_v) - wp.cw_mul(kv, e_a) - wp.cw_mul(ki_on, e_p))
            df_t = (wp.dot(df, b3) + wp.dot(f_d, db3)) * unsaturated
            e_j = (df_t * b3 + f_t * db3) / mass - j_d
            d2f = mass * (s_d - wp.cw_mul(kp, e_a) - wp.cw_mul(kv, e_j)
                          - wp.cw_mul(ki_on, e_v))
        keep = wp.vector(one, one, keep_z)
        r_d, w_d, dw_d = desired_attitude(f_d, wp.cw_mul(df, keep), wp.cw_mul(d2f, keep),
                                          psi, dpsi, ddpsi)
        if full == 2:                                               # 'zero': no rate feedforward
            w_d = wp.vector(zero, zero, zero)
            dw_d = wp.vector(zero, zero, zero)
        rt_rd = wp.transpose(rot) @ r_d
        e_r = vee_skew(wp.transpose(rt_rd))                         # vee(R_d^T R - R^T R_d)/2
        w_ref = rt_rd @ w_d
        dw_ref = rt_rd @ dw_d
        e_w = om - w_ref
        dw = -wp.cw_mul(k_r, e_r) - wp.cw_mul(kw, e_w) - wp.cross(om, w_ref) + dw_ref
        i_r = integral_r
        if authors != 0:                            # the authors' attitude integral
            i_r = integral_r + e_r * dt
            dw = dw - wp.cw_mul(ki_r, i_r)
        moment = wp.cw_mul(inertia, dw) + wp.cross(om, wp.cw_mul(inertia, om))
        f_c, m_c = clip(thrust, moment, max_thrust, moment_limits)
        return f_c, m_c, r_d, e_r, w_d, dw_d, i_r

    @wp.func
    def gain_row(gains: Any, i: int):
        """Gains of vehicle i from a (1, 3) or (N, 3) array."""
        return vec3_at(gains, wp.min(i, gains.shape[0] - 1))

    @wp.func
    def write_output(out: Any, i: int, f: Any, m: Any, r_d: Any, e_r: Any, w_d: Any,
                     dw_d: Any, i_r: Any):
        """out[i] = [wrench (4), R_d row-major (9), e_R, w_d, dw_d, int(e_R) (3 each)]."""
        out[i, 0] = f
        for k in range(3):
            out[i, 1 + k] = m[k]
            out[i, 13 + k] = e_r[k]
            out[i, 16 + k] = w_d[k]
            out[i, 19 + k] = dw_d[k]
            out[i, 22 + k] = i_r[k]
            for c in range(3):
                out[i, 4 + 3 * k + c] = r_d[k, c]

    @wp.kernel
    def law_kernel(rotation: Any, position: Any, velocity: Any, omega: Any, flat: Any,
                   integral: Any, integral_r: Any, kp: Any, kv: Any, k_r: Any, kw: Any, ki: Any,
                   ki_r: Any, mass: Any, inertia: Any, max_thrust: Any, moment_limits: Any,
                   full: int, dt: Any, authors: int, out: Any):
        """geometric_law for vehicle i; flat is the packed FlatReference (N, 18)."""
        i = wp.tid()
        f, m, r_d, e_r, w_d, dw_d, i_r = law(
            mat3_at(rotation, i), vec3_at(position, i), vec3_at(velocity, i),
            vec3_at(omega, i), wp.vector(flat[i, 0], flat[i, 1], flat[i, 2]),
            wp.vector(flat[i, 3], flat[i, 4], flat[i, 5]),
            wp.vector(flat[i, 6], flat[i, 7], flat[i, 8]),
            wp.vector(flat[i, 9], flat[i, 10], flat[i, 11]),
            wp.vector(flat[i, 12], flat[i, 13], flat[i, 14]), flat[i, 15], flat[i, 16],
            flat[i, 17], vec3_at(integral, i), vec3_at(integral_r, i), gain_row(kp, i),
            gain_row(kv, i), gain_row(k_r, i), gain_row(kw, i), gain_row(ki, i),
            gain_row(ki_r, i), mass, wp.vector(inertia[0], inertia[1], inertia[2]),
            max_thrust[0], wp.vector(moment_limits[0], moment_limits[1], moment_limits[2]),
            full, dt, authors)
        write_output(out, i, f, m, r_d, e_r, w_d, dw_d, i_r)

    @wp.kernel
    def attitude_kernel(f0: Any, f1: Any, f2: Any, psi: Any, dpsi: Any, ddpsi: Any,
                        out: Any):
        """desired_attitude of vehicle i into out[i] = [R_d (9), w_d, dw_d]."""
        i = wp.tid()
        r_d, w_d, dw_d = desired_attitude(vec3_at(f0, i), vec3_at(f1, i), vec3_at(f2, i),
                                          psi[i], dpsi[i], ddpsi[i])
        for k in range(3):
            out[i, 9 + k] = w_d[k]
            out[i, 12 + k] = dw_d[k]
            for c in range(3):
                out[i, 3 * k + c] = r_d[k, c]

    @wp.kernel
    def integral_kernel(integral: Any, e_p: Any, ki: Any, dt: Any, limited: int, out: Any):
        """update_integral of vehicle i."""
        i = wp.tid()
        new = update_integral(vec3_at(integral, i), vec3_at(e_p, i), gain_row(ki, i), dt,
                              limited)
        for k in range(3):
            out[i, k] = new[k]

    return {"law": law, "update_integral": update_integral, "gain_row": gain_row,
            "write_output": write_output, "law_kernel": law_kernel,
            "attitude_kernel": attitude_kernel, "integral_kernel": integral_kernel}




_MODULE = KernelModule(_build)
kernel_parts = _MODULE.parts
"""The Warp functions and kernels of this module (built once)."""
_LAW = _MODULE.kernel("law_kernel", lambda wp, s: [
    array_type(wp, s, n) for n in (3, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2)] + [s] + [
    array_type(wp, s, 1)] * 3 + [wp.int32, s, wp.int32, array_type(wp, s, 2)])
_ATTITUDE = _MODULE.kernel("attitude_kernel", lambda wp, s: [
    array_type(wp, s, n) for n in (2, 2, 2, 1, 1, 1, 2)])
_INTEGRAL = _MODULE.kernel("integral_kernel", lambda wp, s: [
    array_type(wp, s, 2), array_type(wp, s, 2), array_type(wp, s, 2), s, wp.int32,
    array_type(wp, s, 2)])

OUTPUT_SIZE = 25
"""Columns of the packed law output: wrench (4), R_d (9), e_R, w_d, dw_d, int(e_R) (3 each)."""


def desired_attitude(force, yaw):
    """Yaw-then-tilt R_d and its body angular velocity / acceleration.

    force: jet (f, f', f'') of the desired force, each (N, 3); yaw: jet (psi, psi', psi''), (N,).
    Returns R_d (N, 3, 3), w_d (N, 3), dw_d (N, 3) (body frame of R_d)."""
    f0 = force[0]
    n, dtype = f0.shape[0], f0.dtype
    out = torch.empty(n, 15, dtype=dtype, device=f0.device)
    _ATTITUDE.launch(n, [*(x.to(dtype) for x in force), *(y.to(dtype) for y in yaw), out],
                     dtype, f0.device)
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
    return GeometricOutput(out[:, 0:4], out[:, 4:13].unflatten(1, (3, 3)), out[:, 13:16],
                           out[:, 16:19], out[:, 19:22], out[:, 22:25])


def check_pid_style(pid_style: str) -> None:
    if pid_style not in PID_STYLES:
        raise ValueError(f"pid_style must be one of {PID_STYLES}, got '{pid_style}'")


def geometric_law(rotation_wb, position_w, velocity_w, omega_b, ref: FlatReference,
                  integral: torch.Tensor, gains: GainTensors, mass: float, inertia: torch.Tensor,
                  plant: Plant, ff_derivatives: str = "full",
                  integral_r: torch.Tensor | None = None, pid_style: str = "project",
                  dt: float = CONTROL_DT) -> GeometricOutput:
    """The law above for N vehicles (COM state, world frame; omega_b body). integral: (N, 3)
    int(e_p) dt (m s; zeros if unused); integral_r: (N, 3) int(e_R) dt before this step (rad s,
    body; None = zeros), advanced by e_R dt (s) in the authors' pid_style. The wrench is
    clipped to the nominal platform limits of `plant` (quad_sim.dynamics.clip_wrench)."""
    if ff_derivatives not in FF_DERIVATIVES:
        raise ValueError(f"ff_derivatives must be one of {FF_DERIVATIVES}, got "
                         f"'{ff_derivatives}'")
    check_pid_style(pid_style)
    n, dtype, device = position_w.shape[0], position_w.dtype, position_w.device
    out = torch.empty(n, OUTPUT_SIZE, dtype=dtype, device=device)
    integral_r = torch.zeros_like(integral) if integral_r is None else integral_r
    _LAW.launch(n, [rotation_wb, position_w, velocity_w, omega_b, pack_flat(ref).to(dtype),
                    integral.to(dtype), integral_r.to(dtype),
                    *(gain_rows(k).to(dtype) for k in law_gains(gains)),
                    float(mass), inertia.to(dtype), plant.max_thrust.to(dtype),
                    plant.moment_limits.to(dtype), FF_CODES[ff_derivatives], float(dt),
                    int(pid_style == "authors"), out],
                dtype, device)
    return unpack_output(out)


def law_gains(gains: GainTensors) -> tuple:
    """(kp, kv, kR, kw, ki, ki_r) of a GainTensors, ki_r zeros when None."""
    ki_r = gains.ki_r if gains.ki_r is not None else torch.zeros_like(gains.ki)
    return gains.kp, gains.kv, gains.kR, gains.kw, gains.ki, ki_r


def update_integral(integral: torch.Tensor, position_error: torch.Tensor, ki: torch.Tensor,
                    dt: float, limited: bool = True) -> torch.Tensor:
    """int(e_p) += e_p dt (m s), limited so that |K_i int| <= INTEGRAL_ACC_LIMIT (anti-windup)
    unless `limited` is False (the authors' PID)."""
    dtype = integral.dtype
    out = torch.empty_like(integral)
    _INTEGRAL.launch(integral.shape[0], [integral, position_error.to(dtype),
                                         gain_rows(ki).to(dtype), float(dt), int(limited), out],
                     dtype, integral.device)
    return out
