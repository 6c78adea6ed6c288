"""Fused Warp kernels of the batched closed loop (the plumbing is quad_eval.closed_loop): the
observation side (reference window + point kinematics) and the physics side (RK4 substeps +
kinematics of the tracked point + the reference at t + dt + tracking errors) of one control
step, each one launch, from the same Warp functions as the separate kernels."""

from typing import Any

import warp as wp

from quad_eval.objective_kernels import write_errors
from quad_sim.dynamics_kernels import integrate, matrix4_of, write_state
from quad_sim.kernel_maths import A1, A2, A3, BOOL1, vec3_at, vec3_of, vec4_at
from quad_sim.state_kernels import point_kinematics, write_point
from quad_sim.tasks_kernels import goal_and_rate, write_window
from quad_sim.warp_core import instantiate


@wp.kernel
def observe_kernel(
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
    ee_offset_b: A1,
    with_ee: int,
    goals: A3,
    rate: A2,
    com: A2,
    ee: A2,
):
    """What a controller observes at t[i]: the reference window (goals, rate), the COM's
    kinematics (com, 19 columns: state_kernels.write_point) and, with with_ee, the
    end-effector's at ee_offset_b (ee)."""
    i = wp.tid()
    write_window(amplitude, frequency, phase, offset, i, t[i], horizon, dt, goals, rate)
    p = vec3_at(position, i)
    v = vec3_at(velocity, i)
    q = vec4_at(quaternion, i)
    om = vec3_at(omega, i)
    zero = type(dt)(0.0)
    cp, cv, cyaw, cw, crot = point_kinematics(p, v, q, om, wp.vector(zero, zero, zero))
    write_point(com, i, cp, cv, cyaw, cw, crot)
    if with_ee != 0:
        ep, ev, eyaw, ew, erot = point_kinematics(p, v, q, om, vec3_of(ee_offset_b))
        write_point(ee, i, ep, ev, eyaw, ew, erot)


@wp.kernel
def step_score_kernel(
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
    amplitude: A2,
    frequency: A2,
    phase: A2,
    offset: A2,
    t_next: A1,
    tracked_b: A1,
    out: A2,
    failed_out: BOOL1,
    point: A2,
    errors: A2,
):
    """`substeps` RK4 steps of vehicle i (out, failed_out as dynamics_kernels.step_kernel),
    then the kinematics of its tracked point at body offset tracked_b (point, 19 columns) and
    its tracking errors against g(t_next[i]), g'(t_next[i]) (errors, 10 columns:
    objective_kernels.write_errors)."""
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
    tp, tv, tyaw, tw, trot = point_kinematics(p, v, q, om, vec3_of(tracked_b))
    write_point(point, i, tp, tv, tyaw, tw, trot)
    goal, rate = goal_and_rate(amplitude, frequency, phase, offset, i, t_next[i])
    write_errors(errors, i, tp, tv, tyaw, tw, goal, rate)


instantiate(observe_kernel, step_score_kernel)
