"""Batched 6-DoF rigid-body dynamics of a quadrotor: one fused Warp kernel (CPU or CUDA).

World frame ENU (gravity -9.81 z), body frame FLU. Input: collective thrust f_T (N) along
body z and body moments M (N m), as a wrench (N, 4) = [f_T, Mx, My, Mz].

Both models first box-clip the commanded wrench to the platform limits ([0, f_max] thrust,
symmetric moment limits; `clip_wrench`).

* Simple: the clipped wrench acts directly.
* Realistic: clipped wrench -> desired rotor speeds by the inverse allocation, clipped to
  [0, Omega_max] (rotor saturation); first-order motor lag Omega' = (Omega_d - Omega) / tau_m,
  solved exactly over the step; the wrench that acts comes from the actual rotor speeds.

Integrator: classical RK4 over one physics step (dt = 0.01 s) on (p, v, q, omega), the wrench
evaluated at the RK stage times, then the quaternion is renormalised (keeps R on SO(3)). RK4 is
chosen because the position error over 3 s of agile flight must stay below 5 mm of a fine
reference integration (explicit Euler at 100 Hz is ~170 mm off); see tests/quad_sim.

One thread integrates one vehicle over all substeps (quad_sim.warp_core: generic in float32 /
float64, zero-copy on the torch tensors). tests/oracle/dynamics_torch.py is an independent
eager-torch transcription the tests compare this kernel with.
"""

import math
from dataclasses import dataclass
from typing import Any

import torch

from quad_sim.state import Plant, State
from quad_sim.vehicles import GRAVITY
from quad_sim.warp_core import KernelModule, as_dtype, funcs

MODELS = ("simple", "realistic")


@dataclass(frozen=True)
class DynamicsConfig:
    """How to integrate the dynamics."""

    model: str = "simple"
    """'simple' or 'realistic'."""
    dt: float = 0.01
    """Physics step, s (100 Hz)."""

    def __post_init__(self):
        if self.model not in MODELS:
            raise ValueError(f"dynamics model must be one of {MODELS}, got '{self.model}'")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dynamics dt must be positive, got {self.dt}")


def _build(wp):
    """The Warp functions and kernels of this module (built on first use)."""
    vec3_at, vec4_at = funcs(wp)["vec3_at"], funcs(wp)["vec4_at"]

    @wp.func
    def clip(f: Any, m: Any, f_max: Any, lim: Any):
        """Box clip: thrust to [0, f_max] N, moments to [-lim, lim] N m per axis."""
        return (wp.min(wp.max(f, type(f)(0.0)), f_max),
                wp.max(wp.min(m, lim), -lim))

    @wp.func
    def rotor_targets(f: Any, m: Any, k_t: Any, alloc_inv: Any, max_speed_sq: Any):
        """Desired rotor speeds (rad/s) for a wrench: Omega^2 = A_unit^-1 [f, M] / k_t,
        clipped to [0, Omega_max^2]."""
        w = alloc_inv * wp.vector(f, m[0], m[1], m[2])
        zero = type(f)(0.0)
        return wp.vector(wp.sqrt(wp.clamp(w[0] / k_t, zero, max_speed_sq)),
                         wp.sqrt(wp.clamp(w[1] / k_t, zero, max_speed_sq)),
                         wp.sqrt(wp.clamp(w[2] / k_t, zero, max_speed_sq)),
                         wp.sqrt(wp.clamp(w[3] / k_t, zero, max_speed_sq)))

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
        body_z = wp.vector(two * (q[0] * q[2] + q[3] * q[1]),
                           two * (q[1] * q[2] - q[3] * q[0]),
                           one - two * (q[0] * q[0] + q[1] * q[1]))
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

    @wp.kernel
    def step_kernel(position: Any, velocity: Any, quaternion: Any, omega: Any, rotor: Any,
                    failed: Any, command: Any, mass: Any, inertia: Any, max_thrust: Any,
                    k_t: Any, moment_limits: Any, alloc: Any, alloc_inv: Any,
                    max_speed_sq: Any, lag_half: Any, lag_full: Any, dt: Any,
                    realistic: int, substeps: int, out: Any, failed_out: Any):
        """`substeps` RK4 steps of one vehicle; out (N, 17) = [p, v, q, omega_b, rotor]."""
        i = wp.tid()
        j = wp.min(i, mass.shape[0] - 1)               # a plant of one vehicle broadcasts
        p = vec3_at(position, i)
        v = vec3_at(velocity, i)
        q = vec4_at(quaternion, i)
        om = vec3_at(omega, i)
        rs = vec4_at(rotor, i)
        cmd = vec4_at(command, i)
        bad = failed[i] or not finite4(cmd)
        if not bad:
            m_i = mass[j]
            jj = vec3_at(inertia, j)
            kt = k_t[j]
            lim = wp.vector(moment_limits[0], moment_limits[1], moment_limits[2])
            a_unit = wp.matrix_from_rows(vec4_at(alloc, 0), vec4_at(alloc, 1),
                                         vec4_at(alloc, 2), vec4_at(alloc, 3))
            a_inv = wp.matrix_from_rows(vec4_at(alloc_inv, 0), vec4_at(alloc_inv, 1),
                                        vec4_at(alloc_inv, 2), vec4_at(alloc_inv, 3))
            f_c, m_c = clip(cmd[0], wp.vector(cmd[1], cmd[2], cmd[3]), max_thrust[j], lim)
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
                d2p, d2v, d2q, d2w = derivative(v + h * d1v, q + h * d1q, om + h * d1w,
                                                fm, mm, m_i, jj)
                d3p, d3v, d3q, d3w = derivative(v + h * d2v, q + h * d2q, om + h * d2w,
                                                fm, mm, m_i, jj)
                d4p, d4v, d4q, d4w = derivative(v + dt * d3v, q + dt * d3q, om + dt * d3w,
                                                f1, m1, m_i, jj)
                c = dt / type(dt)(6.0)
                two = type(dt)(2.0)
                p_new = p + c * (d1p + two * (d2p + d3p) + d4p)
                v_new = v + c * (d1v + two * (d2v + d3v) + d4v)
                q_new = q + c * (d1q + two * (d2q + d3q) + d4q)
                w_new = om + c * (d1w + two * (d2w + d3w) + d4w)
                q_new = q_new / wp.length(q_new)
                if (finite3(p_new) and finite3(v_new) and finite4(q_new) and finite3(w_new)
                        and finite4(rs_new)):
                    p = p_new
                    v = v_new
                    q = q_new
                    om = w_new
                    rs = rs_new
                else:
                    bad = True
                    break
        for k in range(3):
            out[i, k] = p[k]
            out[i, 3 + k] = v[k]
            out[i, 10 + k] = om[k]
        for k in range(4):
            out[i, 6 + k] = q[k]
            out[i, 13 + k] = rs[k]
        failed_out[i] = bad

    @wp.kernel
    def clip_kernel(command: Any, max_thrust: Any, moment_limits: Any, out: Any):
        """Box clip of commanded wrenches (N, 4)."""
        i = wp.tid()
        j = wp.min(i, max_thrust.shape[0] - 1)
        lim = wp.vector(moment_limits[0], moment_limits[1], moment_limits[2])
        f, m = clip(command[i, 0], wp.vector(command[i, 1], command[i, 2], command[i, 3]),
                    max_thrust[j], lim)
        out[i, 0] = f
        for k in range(3):
            out[i, 1 + k] = m[k]

    @wp.kernel
    def rotor_targets_kernel(wrench: Any, k_t: Any, alloc_inv: Any, max_speed_sq: Any,
                             out: Any):
        """Desired rotor speeds (N, 4) rad/s for wrenches (N, 4)."""
        i = wp.tid()
        j = wp.min(i, k_t.shape[0] - 1)
        a_inv = wp.matrix_from_rows(vec4_at(alloc_inv, 0), vec4_at(alloc_inv, 1),
                                    vec4_at(alloc_inv, 2), vec4_at(alloc_inv, 3))
        s = rotor_targets(wrench[i, 0], wp.vector(wrench[i, 1], wrench[i, 2], wrench[i, 3]),
                          k_t[j], a_inv, max_speed_sq)
        for k in range(4):
            out[i, k] = s[k]

    @wp.kernel
    def rotor_wrench_kernel(speed: Any, k_t: Any, alloc: Any, out: Any):
        """Wrenches (N, 4) of rotor speeds (N, 4) rad/s."""
        i = wp.tid()
        j = wp.min(i, k_t.shape[0] - 1)
        a_unit = wp.matrix_from_rows(vec4_at(alloc, 0), vec4_at(alloc, 1),
                                     vec4_at(alloc, 2), vec4_at(alloc, 3))
        f, m = rotor_wrench(vec4_at(speed, i), k_t[j], a_unit)
        out[i, 0] = f
        for k in range(3):
            out[i, 1 + k] = m[k]

    return {"step": step_kernel, "clip": clip_kernel, "targets": rotor_targets_kernel,
            "wrench": rotor_wrench_kernel, "clip_func": clip}




def _a1(wp, s):
    return wp.array(dtype=s, ndim=1)


def _a2(wp, s):
    return wp.array(dtype=s, ndim=2)


_MODULE = KernelModule(_build)
kernel_parts = _MODULE.parts
"""The Warp functions and kernels of this module (built once)."""
_STEP = _MODULE.kernel(
    "step",
    lambda wp, s: [_a2(wp, s)] * 5 + [wp.array(dtype=wp.bool, ndim=1), _a2(wp, s),
                                      _a1(wp, s), _a2(wp, s), _a1(wp, s), _a1(wp, s),
                                      _a1(wp, s), _a2(wp, s), _a2(wp, s), s, s, s, s,
                                      wp.int32, wp.int32, _a2(wp, s),
                                      wp.array(dtype=wp.bool, ndim=1)],
)
_CLIP = _MODULE.kernel("clip", lambda wp, s: [_a2(wp, s), _a1(wp, s), _a1(wp, s), _a2(wp, s)])
_TARGETS = _MODULE.kernel("targets",
                          lambda wp, s: [_a2(wp, s), _a1(wp, s), _a2(wp, s), s, _a2(wp, s)])
_WRENCH = _MODULE.kernel("wrench", lambda wp, s: [_a2(wp, s), _a1(wp, s), _a2(wp, s), _a2(wp, s)])


def _like(plant: Plant, t: torch.Tensor) -> torch.Tensor:
    return t.to(dtype=plant.mass.dtype)


def clip_wrench(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Clip a commanded wrench (N, 4) to [0, f_max] thrust and the symmetric moment limits."""
    wrench = _like(plant, wrench)
    out = torch.empty_like(wrench)
    _CLIP.launch(wrench.shape[0], [wrench, plant.max_thrust, plant.moment_limits, out],
                 wrench.dtype, wrench.device)
    return out


def rotor_speeds_for(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Desired rotor speeds (N, 4) rad/s for a wrench (N, 4) by the inverse allocation,
    saturated to [0, Omega_max]."""
    wrench = _like(plant, wrench)
    out = torch.empty_like(wrench)
    _TARGETS.launch(wrench.shape[0], [wrench, plant.thrust_coefficient,
                                      plant.allocation_unit_inv, plant.max_rotor_speed**2, out],
                    wrench.dtype, wrench.device)
    return out


def wrench_from_rotors(plant: Plant, rotor_speed: torch.Tensor) -> torch.Tensor:
    """Wrench (N, 4) produced by rotor speeds (N, 4): k_t * A_unit @ Omega^2."""
    rotor_speed = _like(plant, rotor_speed)
    out = torch.empty_like(rotor_speed)
    _WRENCH.launch(rotor_speed.shape[0], [rotor_speed, plant.thrust_coefficient,
                                          plant.allocation_unit, out],
                   rotor_speed.dtype, rotor_speed.device)
    return out


_FIELDS = (3, 3, 4, 3, 4)
"""Columns of the step kernel's output: position, velocity, quaternion, omega_b, rotor speeds."""


def step(
    plant: Plant, state: State, command: torch.Tensor, config: DynamicsConfig, substeps: int = 1
) -> State:
    """Advance N vehicles by `substeps` physics steps under the commanded wrench (N, 4),
    held constant (zero-order hold).

    A vehicle whose command or resulting state is non-finite is flagged in `failed` and its
    state is left as it was before the offending step (never propagated)."""
    x = state.position_w
    n, dtype = x.shape[0], x.dtype
    out = torch.empty(n, 17, dtype=dtype, device=x.device)
    failed = torch.empty(n, dtype=torch.bool, device=x.device)
    tau, dt = plant.motor_time_constant, config.dt
    lag_half, lag_full = (math.exp(-dt / 2 / tau), math.exp(-dt / tau)) if tau > 0 else (0.0, 0.0)
    _STEP.launch(n, [
        x, state.velocity_w, state.quaternion_wb, state.omega_b, state.rotor_speed,
        state.failed, as_dtype(command, dtype), plant.mass, plant.inertia, plant.max_thrust,
        plant.thrust_coefficient, plant.moment_limits, plant.allocation_unit,
        plant.allocation_unit_inv, plant.max_rotor_speed**2, lag_half, lag_full, dt,
        int(config.model == "realistic"), int(substeps), out, failed,
    ], dtype, x.device)
    return State(*out.split(_FIELDS, 1), failed)
