"""Warp functions shared by the kernels of several packages (one home per formula), generic in
the scalar type (float32 / float64), and the argument types the kernels are declared with.

Imported only by kernel modules (quad_sim.*_kernels, quad_gc.gc_kernels,
quad_rl.observation_kernels), which the launch plumbing (quad_sim.warp_core.Kernel) imports on
the first launch: importing quad_sim does not load Warp.
"""

import math
from typing import Any

import warp as wp

from quad_sim.warp_core import init

init()  # quiet, forward-only Warp, before any kernel is declared

A1 = wp.array(dtype=Any, ndim=1)
"""A generic 1-D array argument (float32 or float64 per overload)."""
A2 = wp.array(dtype=Any, ndim=2)
A3 = wp.array(dtype=Any, ndim=3)
BOOL1 = wp.array(dtype=wp.bool, ndim=1)

PI = math.pi
TWO_PI = 2.0 * math.pi
"""Module constants, read by the kernels in the precision of their scalar type (a Python float
expression inside a kernel would be evaluated in float32)."""


@wp.func
def wrap(a: Any):
    """Angle wrapped to [-pi, pi) rad, as torch.remainder(a + pi, 2 pi) - pi."""
    two_pi = type(a)(TWO_PI)
    m = wp.mod(a + type(a)(PI), two_pi)
    if m < type(a)(0.0):
        m = m + two_pi
    return m - type(a)(PI)


@wp.func
def yaw_rotate(yaw: Any, r: Any):
    """Rz(yaw) r (world rotation about z of a 3-vector)."""
    c = wp.cos(yaw)
    s = wp.sin(yaw)
    return wp.vector(c * r[0] - s * r[1], s * r[0] + c * r[1], r[2])


@wp.func
def vec3_at(a: Any, i: int):
    """Row i of an (N, 3) array as a vector."""
    return wp.vector(a[i, 0], a[i, 1], a[i, 2])


@wp.func
def vec4_at(a: Any, i: int):
    """Row i of an (N, 4) array as a vector."""
    return wp.vector(a[i, 0], a[i, 1], a[i, 2], a[i, 3])


@wp.func
def mat3_at(a: Any, i: int):
    """Entry i of an (N, 3, 3) array as a matrix."""
    return wp.matrix_from_rows(
        wp.vector(a[i, 0, 0], a[i, 0, 1], a[i, 0, 2]),
        wp.vector(a[i, 1, 0], a[i, 1, 1], a[i, 1, 2]),
        wp.vector(a[i, 2, 0], a[i, 2, 1], a[i, 2, 2]),
    )


@wp.func
def vec3_of(a: Any):
    """A (3,) array as a vector."""
    return wp.vector(a[0], a[1], a[2])


@wp.func
def com_goal(goals: Any, i: int, k: int, convert: int, r: Any):
    """Goal position k of vehicle i (m, world); with convert, that of the COM under a level
    vehicle at the goal yaw holding its end-effector (body offset r) on the goal:
    p_com = p_ee - Rz(psi_d) r (the EE -> COM reference conversion of GC and RL)."""
    p = wp.vector(goals[i, k, 0], goals[i, k, 1], goals[i, k, 2])
    if convert != 0:
        p = p - yaw_rotate(goals[i, k, 3], r)
    return p


@wp.func
def com_goal_velocity(goals: Any, rate: Any, i: int, convert: int, r: Any):
    """v_d of vehicle i (m/s, world); with convert, the COM's:
    v_com = v_ee - psi_d' z_W x (Rz(psi_d) r) (the time derivative of com_goal)."""
    v = wp.vector(rate[i, 0], rate[i, 1], rate[i, 2])
    if convert != 0:
        arm = yaw_rotate(goals[i, 0, 3], r)
        v = v - wp.vector(-rate[i, 3] * arm[1], rate[i, 3] * arm[0], type(arm[0])(0.0))
    return v


@wp.func
def quat_to_matrix(q: Any):
    """R_wb of a unit quaternion q = (x, y, z, w) (the formula of
    quad_sim.rotation.quat_to_matrix)."""
    one = type(q[0])(1.0)
    two = type(q[0])(2.0)
    x = q[0]
    y = q[1]
    z = q[2]
    w = q[3]
    xx = x * x
    yy = y * y
    zz = z * z
    return wp.matrix_from_rows(
        wp.vector(one - two * (yy + zz), two * (x * y - w * z), two * (x * z + w * y)),
        wp.vector(two * (x * y + w * z), one - two * (xx + zz), two * (y * z - w * x)),
        wp.vector(two * (x * z - w * y), two * (y * z + w * x), one - two * (xx + yy)),
    )
