"""The Warp maths of quad_rl.observation (the launch plumbing and the layout live there): the
policy's body-frame error observation and the EE -> COM reference window, generic in float32 /
float64."""

from typing import Any

import warp as wp

from quad_sim.kernel_maths import (
    A1,
    A2,
    A3,
    com_goal,
    com_goal_velocity,
    mat3_at,
    vec3_at,
    vec3_of,
    vec4_at,
    wrap,
)
from quad_sim.state_kernels import point_kinematics
from quad_sim.tasks_kernels import write_window
from quad_sim.warp_core import instantiate


@wp.func
def write_observation(
    out: Any,
    i: int,
    p: Any,
    v: Any,
    yaw: Any,
    om_b: Any,
    rot: Any,
    goals: Any,
    rate: Any,
    r: Any,
    convert: int,
    horizon: int,
):
    """out[i] = the observation vector (quad_rl.observation's docstring) of the observed point
    at p (m), v (m/s), heading yaw (rad), body rates om_b (rad/s), attitude rot (R_wb), against
    the reference window goals[i], rate[i]; with convert, the window is that of the
    end-effector at body offset r and is converted to the COM's."""
    r_bw = wp.transpose(rot)
    e_p = r_bw @ (p - com_goal(goals, i, 0, convert, r))
    e_v = r_bw @ (v - com_goal_velocity(goals, rate, i, convert, r))
    c = wp.cos(goals[i, 0, 3])
    s = wp.sin(goals[i, 0, 3])
    zero = type(c)(0.0)
    r_d = wp.matrix_from_rows(
        wp.vector(c, -s, zero), wp.vector(s, c, zero), wp.vector(zero, zero, type(c)(1.0))
    )
    att = r_bw @ r_d
    z_b = wp.vector(rot[2, 0], rot[2, 1], rot[2, 2])  # world z in the body frame
    e_w = om_b - z_b * rate[i, 3]
    for k in range(3):
        out[i, k] = e_p[k]
        for m in range(3):
            out[i, 3 + 3 * k + m] = att[k, m]
        out[i, 12 + k] = -z_b[k]
        out[i, 15 + k] = e_v[k]
        out[i, 18 + k] = e_w[k]
    for h in range(horizon):
        rel = r_bw @ (com_goal(goals, i, h + 1, convert, r) - p)
        base = 21 + 4 * h
        for k in range(3):
            out[i, base + k] = rel[k]
        out[i, base + 3] = wrap(goals[i, h + 1, 3] - yaw)


@wp.kernel
def observation_kernel(
    position: A2,
    velocity: A2,
    yaw: A1,
    omega_b: A2,
    rotation: A3,
    goals: A3,
    rate: A2,
    offset_b: A1,
    convert: int,
    horizon: int,
    out: A2,
):
    """The observation vector of vehicle i into out[i, :] (write_observation)."""
    i = wp.tid()
    write_observation(
        out,
        i,
        vec3_at(position, i),
        vec3_at(velocity, i),
        yaw[i],
        vec3_at(omega_b, i),
        mat3_at(rotation, i),
        goals,
        rate,
        vec3_of(offset_b),
        convert,
        horizon,
    )


@wp.kernel
def env_observation_kernel(
    amplitude: A2,
    frequency: A2,
    phase: A2,
    offset: A2,
    t: A1,
    horizon: int,
    dt: Any,
    position: A2,
    velocity: A2,
    quaternion: A2,
    omega: A2,
    point_b: A1,
    offset_b: A1,
    convert: int,
    goals: A3,
    rate: A2,
    out: A2,
):
    """One launch for what the RL environment observes at t[i]: the reference window
    (into goals, rate), the kinematics of the observed point at body offset point_b, and the
    observation vector (write_observation; offset_b / convert as observation_kernel's)."""
    i = wp.tid()
    write_window(amplitude, frequency, phase, offset, i, t[i], horizon, dt, goals, rate)
    om_b = vec3_at(omega, i)
    p, v, yaw, _w, rot = point_kinematics(
        vec3_at(position, i), vec3_at(velocity, i), vec4_at(quaternion, i), om_b, vec3_of(point_b)
    )
    write_observation(
        out, i, p, v, yaw, om_b, rot, goals, rate, vec3_of(offset_b), convert, horizon
    )


@wp.kernel
def com_reference_kernel(goals: A3, rate: A2, offset_b: A1, out_goals: A3, out_rate: A2):
    """COM reference window of an EE reference (see com_reference)."""
    i = wp.tid()
    r = wp.vector(offset_b[0], offset_b[1], offset_b[2])
    for k in range(goals.shape[1]):
        p = com_goal(goals, i, k, 1, r)
        for m in range(3):
            out_goals[i, k, m] = p[m]
        out_goals[i, k, 3] = goals[i, k, 3]
    v = com_goal_velocity(goals, rate, i, 1, r)
    for m in range(3):
        out_rate[i, m] = v[m]
    out_rate[i, 3] = rate[i, 3]


instantiate(observation_kernel, env_observation_kernel, com_reference_kernel)
