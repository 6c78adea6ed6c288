"""The Warp maths of quad_sim.dynamics (the launch plumbing lives there): box clip, rotor
allocation, the rigid-body derivative and the RK4 step kernel, generic in float32 / float64."""

from typing import Any

import warp as wp

from quad_sim.kernel_maths import A1, A2, BOOL1, vec3_at, vec3_of, vec4_at
from quad_sim.vehicles import GRAVITY
from quad_sim.warp_core import instantiate


@wp.func
def clip(f: Any, m: Any, f_max: Any, lim: Any):
    """Box clip: thrust to [0, f_max] N, moments to [-lim, lim] N m per axis."""
    return (wp.min(wp.max(f, type(f)(0.0)), f_max), wp.max(wp.min(m, lim), -lim))


@wp.func
def rotor_targets(f: Any, m: Any, k_t: Any, alloc_inv: Any, max_speed_sq: Any):
    """Desired rotor speeds (rad/s) for a wrench: Omega^2 = A_unit^-1 [f, M] / k_t,
    clipped to [0, Omega_max^2]."""
    w = alloc_inv * wp.vector(f, m[0], m[1], m[2])
    zero = type(f)(0.0)
    return wp.vector(
        wp.sqrt(wp.clamp(w[0] / k_t, zero, max_speed_sq)),
        wp.sqrt(wp.clamp(w[1] / k_t, zero, max_speed_sq)),
        wp.sqrt(wp.clamp(w[2] / k_t, zero, max_speed_sq)),
        wp.sqrt(wp.clamp(w[3] / k_t, zero, max_speed_sq)),
    )


@wp.func
def rotor_wrench(speed: Any, k_t: Any, alloc: Any):
    """Wrench k_t A_unit Omega^2 of rotor speeds (rad/s) -> (f_T N, M N m)."""
    w = alloc * wp.cw_mul(speed, speed) * k_t
    return w[0], wp.vector(w[1], w[2], w[3])


@wp.func
def derivative(v: Any, q: Any, om: Any, f: Any, m: Any, mass: Any, inertia: Any):
    """(p', v', q', omega_b') of the rigid body; q = (x, y, z, w) body -> world."""
    one = type(f)(1.0)
    two = type(f)(2.0)
    half = type(f)(0.5)
    body_z = wp.vector(
        two * (q[0] * q[2] + q[3] * q[1]),
        two * (q[1] * q[2] - q[3] * q[0]),
        one - two * (q[0] * q[0] + q[1] * q[1]),
    )
    acc = body_z * (f / mass)
    acc = wp.vector(acc[0], acc[1], acc[2] - type(f)(GRAVITY))
    qv = wp.vector(q[0], q[1], q[2])
    qd = q[3] * om + wp.cross(qv, om)
    q_dot = wp.vector(half * qd[0], half * qd[1], half * qd[2], -half * wp.dot(qv, om))
    w_dot = wp.cw_div(m - wp.cross(om, wp.cw_mul(inertia, om)), inertia)
    return v, acc, q_dot, w_dot


@wp.func
def finite3(a: Any):
    return wp.isfinite(a[0]) and wp.isfinite(a[1]) and wp.isfinite(a[2])


@wp.func
def finite4(a: Any):
    return wp.isfinite(a[0]) and wp.isfinite(a[1]) and wp.isfinite(a[2]) and wp.isfinite(a[3])


@wp.func
def integrate(
    p: Any,
    v: Any,
    q: Any,
    om: Any,
    rs: Any,
    cmd: Any,
    bad: bool,
    m_i: Any,
    jj: Any,
    kt: Any,
    f_max: Any,
    lim: Any,
    a_unit: Any,
    a_inv: Any,
    max_speed_sq: Any,
    lag_half: Any,
    lag_full: Any,
    dt: Any,
    realistic: int,
    substeps: int,
):
    """`substeps` RK4 steps of one vehicle under the commanded wrench cmd (held): the state
    (p, v, q, omega_b, rotor speeds) after them and whether it failed (a non-finite command or
    state; the state is then left as it was before the offending step)."""
    bad = bad or not finite4(cmd)
    if not bad:
        f_c, m_c = clip(cmd[0], wp.vector(cmd[1], cmd[2], cmd[3]), f_max, lim)
        target = rotor_targets(f_c, m_c, kt, a_inv, max_speed_sq)
        f0 = f_c
        fm = f_c
        f1 = f_c
        m0 = m_c
        mm = m_c
        m1 = m_c
        h = dt * type(dt)(0.5)
        for _s in range(substeps):
            rs_new = rs
            if realistic != 0:
                f0, m0 = rotor_wrench(target + (rs - target), kt, a_unit)
                fm, mm = rotor_wrench(target + (rs - target) * lag_half, kt, a_unit)
                rs_new = target + (rs - target) * lag_full
                f1, m1 = rotor_wrench(rs_new, kt, a_unit)
            d1p, d1v, d1q, d1w = derivative(v, q, om, f0, m0, m_i, jj)
            d2p, d2v, d2q, d2w = derivative(v + h * d1v, q + h * d1q, om + h * d1w, fm, mm, m_i, jj)
            d3p, d3v, d3q, d3w = derivative(v + h * d2v, q + h * d2q, om + h * d2w, fm, mm, m_i, jj)
            d4p, d4v, d4q, d4w = derivative(
                v + dt * d3v, q + dt * d3q, om + dt * d3w, f1, m1, m_i, jj
            )
            c = dt / type(dt)(6.0)
            two = type(dt)(2.0)
            p_new = p + c * (d1p + two * (d2p + d3p) + d4p)
            v_new = v + c * (d1v + two * (d2v + d3v) + d4v)
            q_new = q + c * (d1q + two * (d2q + d3q) + d4q)
            w_new = om + c * (d1w + two * (d2w + d3w) + d4w)
            q_new = q_new / wp.length(q_new)
            if (
                finite3(p_new)
                and finite3(v_new)
                and finite4(q_new)
                and finite3(w_new)
                and finite4(rs_new)
            ):
                p = p_new
                v = v_new
                q = q_new
                om = w_new
                rs = rs_new
            else:
                bad = True
                break
    return p, v, q, om, rs, bad


@wp.func
def matrix4_of(a: Any):
    """A (4, 4) array as a matrix."""
    return wp.matrix_from_rows(vec4_at(a, 0), vec4_at(a, 1), vec4_at(a, 2), vec4_at(a, 3))


@wp.func
def write_state(out: Any, i: int, p: Any, v: Any, q: Any, om: Any, rs: Any):
    """out[i, 0:17] = [p, v, q, omega_b, rotor]."""
    for k in range(3):
        out[i, k] = p[k]
        out[i, 3 + k] = v[k]
        out[i, 10 + k] = om[k]
    for k in range(4):
        out[i, 6 + k] = q[k]
        out[i, 13 + k] = rs[k]


@wp.kernel
def step_kernel(
    position: A2,
    velocity: A2,
    quaternion: A2,
    omega: A2,
    rotor: A2,
    failed: BOOL1,
    command: A2,
    mass: A1,
    inertia: A2,
    max_thrust: A1,
    k_t: A1,
    moment_limits: A1,
    alloc: A2,
    alloc_inv: A2,
    max_speed_sq: Any,
    lag_half: Any,
    lag_full: Any,
    dt: Any,
    realistic: int,
    substeps: int,
    out: A2,
    failed_out: BOOL1,
):
    """`substeps` RK4 steps of one vehicle; out (N, 17) = [p, v, q, omega_b, rotor]."""
    i = wp.tid()
    j = wp.min(i, mass.shape[0] - 1)  # a plant of one vehicle broadcasts
    p, v, q, om, rs, bad = integrate(
        vec3_at(position, i),
        vec3_at(velocity, i),
        vec4_at(quaternion, i),
        vec3_at(omega, i),
        vec4_at(rotor, i),
        vec4_at(command, i),
        failed[i],
        mass[j],
        vec3_at(inertia, j),
        k_t[j],
        max_thrust[j],
        vec3_of(moment_limits),
        matrix4_of(alloc),
        matrix4_of(alloc_inv),
        max_speed_sq,
        lag_half,
        lag_full,
        dt,
        realistic,
        substeps,
    )
    write_state(out, i, p, v, q, om, rs)
    failed_out[i] = bad


@wp.kernel
def clip_kernel(command: A2, max_thrust: A1, moment_limits: A1, out: A2):
    """Box clip of commanded wrenches (N, 4)."""
    i = wp.tid()
    j = wp.min(i, max_thrust.shape[0] - 1)
    lim = wp.vector(moment_limits[0], moment_limits[1], moment_limits[2])
    f, m = clip(
        command[i, 0], wp.vector(command[i, 1], command[i, 2], command[i, 3]), max_thrust[j], lim
    )
    out[i, 0] = f
    for k in range(3):
        out[i, 1 + k] = m[k]


@wp.kernel
def rotor_targets_kernel(wrench: A2, k_t: A1, alloc_inv: A2, max_speed_sq: Any, out: A2):
    """Desired rotor speeds (N, 4) rad/s for wrenches (N, 4)."""
    i = wp.tid()
    j = wp.min(i, k_t.shape[0] - 1)
    a_inv = wp.matrix_from_rows(
        vec4_at(alloc_inv, 0), vec4_at(alloc_inv, 1), vec4_at(alloc_inv, 2), vec4_at(alloc_inv, 3)
    )
    s = rotor_targets(
        wrench[i, 0],
        wp.vector(wrench[i, 1], wrench[i, 2], wrench[i, 3]),
        k_t[j],
        a_inv,
        max_speed_sq,
    )
    for k in range(4):
        out[i, k] = s[k]


@wp.kernel
def rotor_wrench_kernel(speed: A2, k_t: A1, alloc: A2, out: A2):
    """Wrenches (N, 4) of rotor speeds (N, 4) rad/s."""
    i = wp.tid()
    j = wp.min(i, k_t.shape[0] - 1)
    a_unit = wp.matrix_from_rows(
        vec4_at(alloc, 0), vec4_at(alloc, 1), vec4_at(alloc, 2), vec4_at(alloc, 3)
    )
    f, m = rotor_wrench(vec4_at(speed, i), k_t[j], a_unit)
    out[i, 0] = f
    for k in range(3):
        out[i, 1 + k] = m[k]


instantiate(step_kernel, clip_kernel, rotor_targets_kernel, rotor_wrench_kernel)
