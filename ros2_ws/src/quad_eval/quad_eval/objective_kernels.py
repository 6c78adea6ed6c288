"""The Warp maths of quad_eval.objective (the launch plumbing and the documentation live
there): tracking errors, the reward rate and its terms, divergence; generic in float32 /
float64."""

from typing import Any

import warp as wp

from quad_eval.objective import MAX_REWARD
from quad_sim.kernel_maths import A1, A2, A3, BOOL1, vec3_at, vec4_at, wrap
from quad_sim.warp_core import instantiate


@wp.func
def write_errors(out: Any, i: int, p: Any, v: Any, yaw: Any, w: Any, goal: Any, rate: Any):
    """out[i] (10,) = [p - p_d (m), wrap(psi - psi_d) (rad), v - v_d (m/s),
    omega_w - (0, 0, psi_d') (rad/s)], world frame; goal = g(t), rate = g'(t) (4-vectors)."""
    for k in range(3):
        out[i, k] = p[k] - goal[k]
        out[i, 4 + k] = v[k] - rate[k]
    out[i, 3] = wrap(yaw - goal[3])
    out[i, 7] = w[0]
    out[i, 8] = w[1]
    out[i, 9] = w[2] - rate[3]


@wp.kernel
def errors_kernel(position: A2, velocity: A2, yaw: A1, omega: A2, goals: A3, rate: A2,
                  out: A2):
    """write_errors of vehicle i against point 0 of its reference window."""
    i = wp.tid()
    write_errors(out, i, vec3_at(position, i), vec3_at(velocity, i), yaw[i], vec3_at(omega, i),
                 wp.vector(goals[i, 0, 0], goals[i, 0, 1], goals[i, 0, 2], goals[i, 0, 3]),
                 vec4_at(rate, i))


@wp.func
def terms(e: Any, yaw: Any, v: Any, w: Any, delta_p: Any, linear: int):
    """The four terms of r/dt: tracking kernel, yaw, velocity and rate penalties."""
    sq = wp.dot(e, e)
    if linear != 0:
        sq = wp.sqrt(sq)
    return wp.vector(type(delta_p)(MAX_REWARD) * wp.exp(-sq / delta_p),
                     -type(delta_p)(4.0) * wp.abs(yaw),
                     -type(delta_p)(0.05) * wp.length(v),
                     -type(delta_p)(0.01) * wp.length(w))


@wp.func
def terms_of(position: Any, yaw: Any, velocity: Any, omega: Any, i: int, delta_p: Any,
             linear: int):
    """terms() of vehicle i's errors."""
    return terms(vec3_at(position, i), yaw[i], vec3_at(velocity, i), vec3_at(omega, i),
                 delta_p, linear)


@wp.kernel
def reward_kernel(position: A2, yaw: A1, velocity: A2, omega: A2, delta_p: Any, linear: int,
                  out: A1):
    """r/dt (N,) of SPEC.md from the errors."""
    i = wp.tid()
    t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
    out[i] = t[0] + t[1] + t[2] + t[3]


@wp.kernel
def terms_kernel(position: A2, yaw: A1, velocity: A2, omega: A2, delta_p: Any, linear: int,
                 out: A2):
    """out (N, 4): the terms of r/dt, which sum to reward_kernel's value."""
    i = wp.tid()
    t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
    for k in range(4):
        out[i, k] = t[k]


@wp.kernel
def diverged_kernel(position: A2, yaw: A1, velocity: A2, omega: A2, limit: Any, out: BOOL1):
    """True where an error is non-finite or |p - p_d| > limit (m)."""
    i = wp.tid()
    e = vec3_at(position, i)
    v = vec3_at(velocity, i)
    w = vec3_at(omega, i)
    finite = wp.isfinite(yaw[i])
    for k in range(3):
        finite = finite and wp.isfinite(e[k]) and wp.isfinite(v[k]) and wp.isfinite(w[k])
    out[i] = not finite or wp.length(e) > limit


instantiate(errors_kernel, reward_kernel, terms_kernel, diverged_kernel)
