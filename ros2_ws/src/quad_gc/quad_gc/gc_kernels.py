"""The Warp maths of the geometric controller (the launch plumbing lives in quad_gc.geometric,
quad_gc.reference_derivatives and quad_gc.controller): second-order jets, the yaw-then-tilt
desired attitude, the integrals, the law, the reference fit from the window and the fused
control-step kernel, generic in float32 / float64. The law is documented in quad_gc.geometric.
"""

from typing import Any

import warp as wp

from quad_gc.geometric import F_EPS_SQ, INTEGRAL_ACC_LIMIT, MIN_THRUST_ACC, TILT_EPS
from quad_sim.dynamics_kernels import clip
from quad_sim.kernel_maths import (
    A1,
    A2,
    A3,
    com_goal,
    com_goal_velocity,
    mat3_at,
    quat_to_matrix,
    vec3_at,
    vec3_of,
    wrap,
)
from quad_sim.vehicles import GRAVITY
from quad_sim.warp_core import instantiate


@wp.func
def jmul(a: Any, b: Any):
    """Jet of a product: (a b, a' b + a b', a'' b + 2 a' b' + a b'')."""
    return wp.vector(
        a[0] * b[0],
        a[1] * b[0] + a[0] * b[1],
        a[2] * b[0] + type(a[0])(2.0) * a[1] * b[1] + a[0] * b[2],
    )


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
    return wp.vector(h * (m[2, 1] - m[1, 2]), h * (m[0, 2] - m[2, 0]), h * (m[1, 0] - m[0, 1]))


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
    ux = jmul(component(f0, f1, f2, 0), y)  # unit thrust direction
    uy = jmul(component(f0, f1, f2, 1), y)
    uz = jmul(component(f0, f1, f2, 2), y)
    cs = wp.cos(psi)
    sn = wp.sin(psi)
    c = wp.vector(cs, -sn * dpsi, -cs * dpsi * dpsi - sn * ddpsi)
    s = wp.vector(sn, cs * dpsi, -sn * dpsi * dpsi + cs * ddpsi)
    a = jmul(c, ux) + jmul(s, uy)  # n = Rz(psi)^T u
    b = jmul(c, uy) - jmul(s, ux)
    w = jrecip(wp.vector(one + uz[0], uz[1], uz[2]), type(psi)(TILT_EPS))
    aw = jmul(a, w)
    bw = jmul(b, w)
    abw = jmul(a, bw)
    e = wp.vector(one, zero, zero)
    t00 = e - jmul(a, aw)  # T(n), rows t0, t1, t2
    t01 = -abw
    t02 = a
    t10 = -abw
    t11 = e - jmul(b, bw)
    t12 = b
    r00 = jmul(c, t00) - jmul(s, t10)  # rows of Rz(psi) T
    r01 = jmul(c, t01) - jmul(s, t11)
    r02 = jmul(c, t02) - jmul(s, t12)
    r10 = jmul(s, t00) + jmul(c, t10)
    r11 = jmul(s, t01) + jmul(c, t11)
    r12 = jmul(s, t02) + jmul(c, t12)
    rot0 = wp.matrix_from_rows(
        jrow(r00, r01, r02, 0), jrow(r10, r11, r12, 0), wp.vector(-a[0], -b[0], uz[0])
    )
    rot1 = wp.matrix_from_rows(
        jrow(r00, r01, r02, 1), jrow(r10, r11, r12, 1), wp.vector(-a[1], -b[1], uz[1])
    )
    rot2 = wp.matrix_from_rows(
        jrow(r00, r01, r02, 2), jrow(r10, r11, r12, 2), wp.vector(-a[2], -b[2], uz[2])
    )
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
def law(
    rot: Any,
    p: Any,
    v: Any,
    om: Any,
    p_d: Any,
    v_d: Any,
    a_d: Any,
    j_d: Any,
    s_d: Any,
    psi: Any,
    dpsi: Any,
    ddpsi: Any,
    integral: Any,
    integral_r: Any,
    kp: Any,
    kv: Any,
    k_r: Any,
    kw: Any,
    ki: Any,
    ki_r: Any,
    mass: Any,
    inertia: Any,
    max_thrust: Any,
    moment_limits: Any,
    full: int,
    dt: Any,
    authors: int,
):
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
    if authors == 0:  # the project's anti-windup
        i_acc = wp.vector(
            wp.clamp(i_raw[0], -lim, lim),
            wp.clamp(i_raw[1], -lim, lim),
            wp.clamp(i_raw[2], -lim, lim),
        )
    acc = a_d + g - wp.cw_mul(kp, e_p) - wp.cw_mul(kv, e_v) - i_acc
    keep_z = one
    if acc[2] < type(mass)(MIN_THRUST_ACC):  # upper hemisphere only (module docstring)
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
        db3 = rot @ wp.vector(om[1], -om[0], zero)  # R (w x e3)
        f_t = wp.min(wp.max(thrust, zero), max_thrust)
        unsaturated = zero
        if thrust >= zero and thrust <= max_thrust:
            unsaturated = one
        e_a = f_t * b3 / mass - g - a_d
        df = mass * (j_d - wp.cw_mul(kp, e_v) - wp.cw_mul(kv, e_a) - wp.cw_mul(ki_on, e_p))
        df_t = (wp.dot(df, b3) + wp.dot(f_d, db3)) * unsaturated
        e_j = (df_t * b3 + f_t * db3) / mass - j_d
        d2f = mass * (s_d - wp.cw_mul(kp, e_a) - wp.cw_mul(kv, e_j) - wp.cw_mul(ki_on, e_v))
    keep = wp.vector(one, one, keep_z)
    r_d, w_d, dw_d = desired_attitude(
        f_d, wp.cw_mul(df, keep), wp.cw_mul(d2f, keep), psi, dpsi, ddpsi
    )
    if full == 2:  # 'zero': no rate feedforward
        w_d = wp.vector(zero, zero, zero)
        dw_d = wp.vector(zero, zero, zero)
    rt_rd = wp.transpose(rot) @ r_d
    e_r = vee_skew(wp.transpose(rt_rd))  # vee(R_d^T R - R^T R_d)/2
    w_ref = rt_rd @ w_d
    dw_ref = rt_rd @ dw_d
    e_w = om - w_ref
    dw = -wp.cw_mul(k_r, e_r) - wp.cw_mul(kw, e_w) - wp.cross(om, w_ref) + dw_ref
    i_r = integral_r
    if authors != 0:  # the authors' attitude integral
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
def write_output(
    out: Any, i: int, f: Any, m: Any, r_d: Any, e_r: Any, w_d: Any, dw_d: Any, i_r: Any
):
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
def law_kernel(
    rotation: A3,
    position: A2,
    velocity: A2,
    omega: A2,
    flat: A2,
    integral: A2,
    integral_r: A2,
    kp: A2,
    kv: A2,
    k_r: A2,
    kw: A2,
    ki: A2,
    ki_r: A2,
    mass: Any,
    inertia: A1,
    max_thrust: A1,
    moment_limits: A1,
    full: int,
    dt: Any,
    authors: int,
    out: A2,
):
    """geometric_law for vehicle i; flat is the packed FlatReference (N, 18)."""
    i = wp.tid()
    f, m, r_d, e_r, w_d, dw_d, i_r = law(
        mat3_at(rotation, i),
        vec3_at(position, i),
        vec3_at(velocity, i),
        vec3_at(omega, i),
        wp.vector(flat[i, 0], flat[i, 1], flat[i, 2]),
        wp.vector(flat[i, 3], flat[i, 4], flat[i, 5]),
        wp.vector(flat[i, 6], flat[i, 7], flat[i, 8]),
        wp.vector(flat[i, 9], flat[i, 10], flat[i, 11]),
        wp.vector(flat[i, 12], flat[i, 13], flat[i, 14]),
        flat[i, 15],
        flat[i, 16],
        flat[i, 17],
        vec3_at(integral, i),
        vec3_at(integral_r, i),
        gain_row(kp, i),
        gain_row(kv, i),
        gain_row(k_r, i),
        gain_row(kw, i),
        gain_row(ki, i),
        gain_row(ki_r, i),
        mass,
        wp.vector(inertia[0], inertia[1], inertia[2]),
        max_thrust[0],
        wp.vector(moment_limits[0], moment_limits[1], moment_limits[2]),
        full,
        dt,
        authors,
    )
    write_output(out, i, f, m, r_d, e_r, w_d, dw_d, i_r)


@wp.kernel
def attitude_kernel(f0: A2, f1: A2, f2: A2, psi: A1, dpsi: A1, ddpsi: A1, out: A2):
    """desired_attitude of vehicle i into out[i] = [R_d (9), w_d, dw_d]."""
    i = wp.tid()
    r_d, w_d, dw_d = desired_attitude(
        vec3_at(f0, i), vec3_at(f1, i), vec3_at(f2, i), psi[i], dpsi[i], ddpsi[i]
    )
    for k in range(3):
        out[i, 9 + k] = w_d[k]
        out[i, 12 + k] = dw_d[k]
        for c in range(3):
            out[i, 3 * k + c] = r_d[k, c]


@wp.kernel
def integral_kernel(integral: A2, e_p: A2, ki: A2, dt: Any, limited: int, out: A2):
    """update_integral of vehicle i."""
    i = wp.tid()
    new = update_integral(vec3_at(integral, i), vec3_at(e_p, i), gain_row(ki, i), dt, limited)
    for k in range(3):
        out[i, k] = new[k]


@wp.func
def window_reference(
    goals: Any, rate: Any, weights: Any, i: int, ff: int, convert: int, r: Any, dt: Any
):
    """COM reference (p, v, a, j, s, psi, psi', psi'') of vehicle i from its window: mode
    ff fits the horizon (fit_weights); otherwise a, j, s and psi'' are zero."""
    zero = type(dt)(0.0)
    p0 = com_goal(goals, i, 0, convert, r)
    yaw = goals[i, 0, 3]
    yaw_rate = rate[i, 3]
    v = com_goal_velocity(goals, rate, i, convert, r)
    a = wp.vector(zero, zero, zero)
    j = wp.vector(zero, zero, zero)
    s = wp.vector(zero, zero, zero)
    yaw_acc = zero
    if ff != 0:
        for k in range(goals.shape[1] - 1):
            tau = type(dt)(k + 1) * dt
            dp = (com_goal(goals, i, k + 1, convert, r) - p0) - tau * v
            dy = wrap(goals[i, k + 1, 3] - yaw) - tau * yaw_rate
            a = a + weights[0, k] * dp
            j = j + weights[1, k] * dp
            s = s + weights[2, k] * dp
            yaw_acc = yaw_acc + weights[0, k] * dy
    return p0, v, a, j, s, yaw, yaw_rate, yaw_acc


@wp.kernel
def reference_kernel(
    goals: A3, rate: A2, weights: A2, ff: int, convert: int, offset_b: A1, dt: Any, out: A2
):
    """Packed FlatReference (N, 18) of each vehicle's window."""
    i = wp.tid()
    r = wp.vector(offset_b[0], offset_b[1], offset_b[2])
    p, v, a, j, s, yaw, yaw_rate, yaw_acc = window_reference(
        goals, rate, weights, i, ff, convert, r, dt
    )
    for c in range(3):
        out[i, c] = p[c]
        out[i, 3 + c] = v[c]
        out[i, 6 + c] = a[c]
        out[i, 9 + c] = j[c]
        out[i, 12 + c] = s[c]
    out[i, 15] = yaw
    out[i, 16] = yaw_rate
    out[i, 17] = yaw_acc


@wp.kernel
def control_kernel(
    quaternion: A2,
    position: A2,
    velocity: A2,
    omega: A2,
    goals: A3,
    rate: A2,
    weights: A2,
    ff: int,
    convert: int,
    offset_b: A1,
    dt: Any,
    pid: int,
    integral: A2,
    kp: A2,
    kv: A2,
    k_r: A2,
    kw: A2,
    ki: A2,
    ki_r: A2,
    mass: Any,
    inertia: A1,
    max_thrust: A1,
    moment_limits: A1,
    full: int,
    out: A2,
    integral_out: A2,
):
    """One control step of vehicle i: COM reference from the window, the PID integrals, the
    law; out as geometric.OUTPUT_SIZE columns. pid: 0 no integral, 1 the project's, 2 the
    authors' (controller.PID_CODES); integral (N, 6)."""
    i = wp.tid()
    p_d, v_d, a_d, j_d, s_d, psi, dpsi, ddpsi = window_reference(
        goals, rate, weights, i, ff, convert, vec3_of(offset_b), dt
    )
    p = vec3_at(position, i)
    ki_i = gain_row(ki, i)
    acc_int = vec3_at(integral, i)
    att_int = wp.vector(integral[i, 3], integral[i, 4], integral[i, 5])
    authors = 0
    if pid == 2:
        authors = 1
    if pid != 0:
        acc_int = update_integral(acc_int, p - p_d, ki_i, dt, 1 - authors)
    rot = quat_to_matrix(
        wp.vector(quaternion[i, 0], quaternion[i, 1], quaternion[i, 2], quaternion[i, 3])
    )
    fo, mo, r_d, e_r, w_d, dw_d, att_int = law(
        rot,
        p,
        vec3_at(velocity, i),
        vec3_at(omega, i),
        p_d,
        v_d,
        a_d,
        j_d,
        s_d,
        psi,
        dpsi,
        ddpsi,
        acc_int,
        att_int,
        gain_row(kp, i),
        gain_row(kv, i),
        gain_row(k_r, i),
        gain_row(kw, i),
        ki_i,
        gain_row(ki_r, i),
        mass,
        vec3_of(inertia),
        max_thrust[0],
        vec3_of(moment_limits),
        full,
        dt,
        authors,
    )
    write_output(out, i, fo, mo, r_d, e_r, w_d, dw_d, att_int)
    for k in range(3):
        integral_out[i, k] = acc_int[k]
        integral_out[i, 3 + k] = att_int[k]


instantiate(law_kernel, attitude_kernel, integral_kernel, reference_kernel, control_kernel)
