"""The Warp maths of quad_rl.observation (the launch plumbing and the layout live there): the
policy's body-frame error observation and the EE -> COM reference window, generic in float32 /
float64."""

import warp as wp

from quad_sim.kernel_maths import A1, A2, A3, com_goal, com_goal_velocity, mat3_at, vec3_at, wrap
from quad_sim.warp_core import instantiate


@wp.kernel
def observation_kernel(position: A2, velocity: A2, yaw: A1, omega_b: A2, rotation: A3,
                       goals: A3, rate: A2, offset_b: A1, convert: int, horizon: int, out: A2):
    """The observation vector (module docstring) of vehicle i into out[i, :]."""
    i = wp.tid()
    r = wp.vector(offset_b[0], offset_b[1], offset_b[2])
    rot = mat3_at(rotation, i)
    r_bw = wp.transpose(rot)
    p = vec3_at(position, i)
    e_p = r_bw @ (p - com_goal(goals, i, 0, convert, r))
    e_v = r_bw @ (vec3_at(velocity, i) - com_goal_velocity(goals, rate, i, convert, r))
    c = wp.cos(goals[i, 0, 3])
    s = wp.sin(goals[i, 0, 3])
    zero = type(c)(0.0)
    r_d = wp.matrix_from_rows(wp.vector(c, -s, zero), wp.vector(s, c, zero),
                              wp.vector(zero, zero, type(c)(1.0)))
    att = r_bw @ r_d
    z_b = wp.vector(rot[2, 0], rot[2, 1], rot[2, 2])      # world z in the body frame
    e_w = vec3_at(omega_b, i) - z_b * rate[i, 3]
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
        out[i, base + 3] = wrap(goals[i, h + 1, 3] - yaw[i])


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


instantiate(observation_kernel, com_reference_kernel)
