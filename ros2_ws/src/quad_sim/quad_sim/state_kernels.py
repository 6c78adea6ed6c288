"""The Warp maths of quad_sim.state.point_state (the launch plumbing lives there): the
kinematics of a body-fixed point, generic in float32 / float64."""

from typing import Any

import warp as wp

from quad_sim.kernel_maths import A1, A2, A3, quat_to_matrix, vec3_at, vec3_of, vec4_at
from quad_sim.warp_core import instantiate


@wp.func
def point_kinematics(p: Any, v: Any, q: Any, om: Any, r: Any):
    """(p, v, yaw, omega_w, R_wb) of the point at body offset r (m) of a vehicle with COM
    position p (m), velocity v (m/s), attitude q (x, y, z, w) and body rates om (rad/s):
    p + R r, v + R (omega_b x r), atan2(R10, R00), R omega_b."""
    rot = quat_to_matrix(q)
    return (p + rot @ r, v + rot @ wp.cross(om, r), wp.atan2(rot[1, 0], rot[0, 0]), rot @ om, rot)


@wp.func
def write_point(out: Any, i: int, p: Any, v: Any, yaw: Any, w: Any, rot: Any):
    """out[i, 0:19] = [p (m), v (m/s), yaw (rad), omega_w (rad/s), R_wb row-major]."""
    for k in range(3):
        out[i, k] = p[k]
        out[i, 3 + k] = v[k]
        out[i, 7 + k] = w[k]
        for c in range(3):
            out[i, 10 + 3 * k + c] = rot[k, c]
    out[i, 6] = yaw


@wp.kernel
def point_kernel(position: A2, velocity: A2, quaternion: A2, omega: A2, offset_b: A1, out: A2):
    """out (N, 19) = point_kinematics of the point at offset_b (body, m) of vehicle i."""
    i = wp.tid()
    p, v, yaw, w, rot = point_kinematics(
        vec3_at(position, i),
        vec3_at(velocity, i),
        vec4_at(quaternion, i),
        vec3_at(omega, i),
        vec3_of(offset_b),
    )
    write_point(out, i, p, v, yaw, w, rot)


@wp.kernel
def matrix_kernel(q: A2, out: A3):
    """out (M, 3, 3) = R_wb of the quaternions q (M, 4) (quad_sim.rotation.quat_to_matrix)."""
    i = wp.tid()
    r = quat_to_matrix(vec4_at(q, i))
    for k in range(3):
        for c in range(3):
            out[i, k, c] = r[k, c]


instantiate(point_kernel, matrix_kernel)
