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
def errors_kernel(position: A2, velocity: A2, yaw: A1, omega: A2, goals: A3, rate: A2, out: A2):
    """write_errors of vehicle i against point 0 of its reference window."""
    i = wp.tid()
    write_errors(
        out,
        i,
        vec3_at(position, i),
        vec3_at(velocity, i),
        yaw[i],
        vec3_at(omega, i),
        wp.vector(goals[i, 0, 0], goals[i, 0, 1], goals[i, 0, 2], goals[i, 0, 3]),
        vec4_at(rate, i),
    )


@wp.func
def terms(e: Any, yaw: Any, v: Any, w: Any, delta_p: Any, linear: int):
    """The four terms of r/dt: tracking kernel, yaw, velocity and rate penalties."""
    sq = wp.dot(e, e)
    if linear != 0:
        sq = wp.sqrt(sq)
    return wp.vector(
        type(delta_p)(MAX_REWARD) * wp.exp(-sq / delta_p),
        -type(delta_p)(4.0) * wp.abs(yaw),
        -type(delta_p)(0.05) * wp.length(v),
        -type(delta_p)(0.01) * wp.length(w),
    )


@wp.func
def terms_of(position: Any, yaw: Any, velocity: Any, omega: Any, i: int, delta_p: Any, linear: int):
    """terms() of vehicle i's errors."""
    return terms(
        vec3_at(position, i), yaw[i], vec3_at(velocity, i), vec3_at(omega, i), delta_p, linear
    )


@wp.kernel
def reward_kernel(
    position: A2, yaw: A1, velocity: A2, omega: A2, delta_p: Any, linear: int, out: A1
):
    """r/dt (N,) of SPEC.md from the errors."""
    i = wp.tid()
    t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
    out[i] = t[0] + t[1] + t[2] + t[3]


@wp.kernel
def terms_kernel(
    position: A2, yaw: A1, velocity: A2, omega: A2, delta_p: Any, linear: int, out: A2
):
    """out (N, 4): the terms of r/dt, which sum to reward_kernel's value."""
    i = wp.tid()
    t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
    for k in range(4):
        out[i, k] = t[k]


@wp.func
def diverged_of(e: Any, yaw: Any, v: Any, w: Any, limit: Any):
    """An error is non-finite or |p - p_d| > limit (m)."""
    finite = wp.isfinite(yaw)
    for k in range(3):
        finite = finite and wp.isfinite(e[k]) and wp.isfinite(v[k]) and wp.isfinite(w[k])
    return not finite or wp.length(e) > limit


@wp.kernel
def diverged_kernel(position: A2, yaw: A1, velocity: A2, omega: A2, limit: Any, out: BOOL1):
    """True where an error is non-finite or |p - p_d| > limit (m)."""
    i = wp.tid()
    out[i] = diverged_of(
        vec3_at(position, i), yaw[i], vec3_at(velocity, i), vec3_at(omega, i), limit
    )


F64 = wp.array(dtype=wp.float64, ndim=1)


@wp.kernel
def accumulate_kernel(
    position: A2,
    yaw: A1,
    velocity: A2,
    omega: A2,
    failed_state: BOOL1,
    with_state: int,
    limit: Any,
    delta_p: Any,
    linear: int,
    step: int,
    failure_reward: wp.float64,
    reward_sum: F64,
    pos_sq_sum: F64,
    yaw_sq_sum: F64,
    flown: F64,
    failed: BOOL1,
    failed_step: wp.array(dtype=wp.int64, ndim=1),
    reward: F64,
):
    """One control step of quad_eval.metrics.EpisodeAccumulator.add for episode i: divergence
    (or failed_state when with_state), the step's reward r/dt (failure_reward from the
    failure on; float64 sums) and the flown steps' squared position / yaw errors."""
    i = wp.tid()
    e = vec3_at(position, i)
    v = vec3_at(velocity, i)
    w = vec3_at(omega, i)
    now = diverged_of(e, yaw[i], v, w, limit)
    if with_state != 0:
        now = now or failed_state[i]
    if now and not failed[i]:
        failed_step[i] = wp.int64(step)
    gone = failed[i] or now
    failed[i] = gone
    r = failure_reward
    if not gone:
        t = terms(e, yaw[i], v, w, delta_p, linear)
        r = wp.float64(t[0] + t[1] + t[2] + t[3])
        pos_err = wp.float64(wp.length(e))
        yaw_err = wp.float64(wp.abs(yaw[i]))
        pos_sq_sum[i] = pos_sq_sum[i] + pos_err * pos_err
        yaw_sq_sum[i] = yaw_sq_sum[i] + yaw_err * yaw_err
        flown[i] = flown[i] + wp.float64(1.0)
    reward_sum[i] = reward_sum[i] + r
    reward[i] = r


instantiate(errors_kernel, reward_kernel, terms_kernel, diverged_kernel, accumulate_kernel)
