"""The objective of SPEC.md, identical for RL training, GC tuning and evaluation (Warp kernels
on torch tensors; tests/oracle/objective_torch.py is the eager-torch oracle).

Per control step: r/dt = 15 exp(-|p - p_d|^2 / delta_p) - 4 |wrap(psi - psi_d)|
                         - 0.05 |v - v_d| - 0.01 |omega - omega_d|,
with omega_d = (0, 0, psi_d') in the world frame, all of the tracked point. The average reward of
a rollout is the mean of r/dt over its control steps (maximum 15).

A rollout diverges when its state is non-finite or its position error exceeds 10 m. From the
step it diverges on, every remaining step scores FAILURE_STEP_REWARD (-100, far below anything
a finite flight within 10 m can score), so crashing never beats flying badly.
"""

import math
from dataclasses import dataclass
from typing import Any

import torch

from quad_sim.state import PointState
from quad_sim.tasks import ReferenceWindow
from quad_sim.warp_core import KernelModule, array_type, as_dtype, funcs

MAX_REWARD = 15.0
FAILURE_STEP_REWARD = -100.0
DIVERGENCE_DISTANCE = 10.0
"""Position error (m) beyond which a rollout has diverged."""
KERNELS = ("squared", "linear")


@dataclass(frozen=True)
class ObjectiveConfig:
    delta_p: float = 0.1
    """Position tolerance delta_p (m^2 for the squared kernel, m for the linear one)."""
    kernel: str = "squared"
    """'squared' (authors' code, default) or 'linear' (paper text)."""

    def __post_init__(self):
        if self.kernel not in KERNELS:
            raise ValueError(f"objective kernel must be one of {KERNELS}, got '{self.kernel}'")
        if not (self.delta_p > 0 and math.isfinite(self.delta_p)):
            raise ValueError(f"objective delta_p must be positive, got {self.delta_p}")


@dataclass(frozen=True)
class StepErrors:
    """Tracking errors of N vehicles at one control step."""

    position: torch.Tensor
    """(N, 3) p - p_d, m (world)."""
    yaw: torch.Tensor
    """(N,) wrap(psi - psi_d), rad."""
    velocity: torch.Tensor
    """(N, 3) v - v_d, m/s."""
    omega: torch.Tensor
    """(N, 3) omega - omega_d (world), rad/s."""


def _build(wp):
    f = funcs(wp)
    wrap, vec3_at = f["wrap"], f["vec3_at"]

    @wp.kernel
    def errors_kernel(position: Any, velocity: Any, yaw: Any, omega: Any, goals: Any,
                      rate: Any, out: Any):
        """out (N, 10) = [p - p_d (m), wrap(psi - psi_d) (rad), v - v_d (m/s),
        omega_w - (0, 0, psi_d') (rad/s)], world frame."""
        i = wp.tid()
        for k in range(3):
            out[i, k] = position[i, k] - goals[i, 0, k]
            out[i, 4 + k] = velocity[i, k] - rate[i, k]
        out[i, 3] = wrap(yaw[i] - goals[i, 0, 3])
        out[i, 7] = omega[i, 0]
        out[i, 8] = omega[i, 1]
        out[i, 9] = omega[i, 2] - rate[i, 3]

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
    def reward_kernel(position: Any, yaw: Any, velocity: Any, omega: Any, delta_p: Any,
                      linear: int, out: Any):
        """r/dt (N,) of SPEC.md from the errors."""
        i = wp.tid()
        t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
        out[i] = t[0] + t[1] + t[2] + t[3]

    @wp.kernel
    def terms_kernel(position: Any, yaw: Any, velocity: Any, omega: Any, delta_p: Any,
                     linear: int, out: Any):
        """out (N, 4): the terms of r/dt, which sum to reward_kernel's value."""
        i = wp.tid()
        t = terms_of(position, yaw, velocity, omega, i, delta_p, linear)
        for k in range(4):
            out[i, k] = t[k]

    @wp.kernel
    def diverged_kernel(position: Any, yaw: Any, velocity: Any, omega: Any, limit: Any,
                        out: Any):
        """True where an error is non-finite or |p - p_d| > limit (m)."""
        i = wp.tid()
        e = vec3_at(position, i)
        v = vec3_at(velocity, i)
        w = vec3_at(omega, i)
        finite = wp.isfinite(yaw[i])
        for k in range(3):
            finite = finite and wp.isfinite(e[k]) and wp.isfinite(v[k]) and wp.isfinite(w[k])
        out[i] = not finite or wp.length(e) > limit

    return {"errors": errors_kernel, "reward": reward_kernel, "terms": terms_kernel,
            "diverged": diverged_kernel}




_MODULE = KernelModule(_build)
_ERRORS = _MODULE.kernel("errors", lambda wp, s: [array_type(wp, s, n) for n in
                                                  (2, 2, 1, 2, 3, 2, 2)])
_REWARD = _MODULE.kernel("reward", lambda wp, s: [array_type(wp, s, n) for n in (2, 1, 2, 2)]
                 + [s, wp.int32, array_type(wp, s, 1)])
_TERMS = _MODULE.kernel("terms", lambda wp, s: [array_type(wp, s, n) for n in (2, 1, 2, 2)]
                 + [s, wp.int32, array_type(wp, s, 2)])
REWARD_TERMS = ("tracking", "yaw", "velocity", "rate")
"""The terms of r/dt, in reward_terms' column order."""
_DIVERGED = _MODULE.kernel("diverged", lambda wp, s: [array_type(wp, s, n) for n in
                                                      (2, 1, 2, 2)]
                   + [s, array_type(wp, wp.bool, 1)])


def tracking_errors(point: PointState, reference: ReferenceWindow) -> StepErrors:
    position = point.position_w
    n, dtype = position.shape[0], position.dtype
    out = torch.empty(n, 10, dtype=dtype, device=position.device)
    _ERRORS.launch(n, [position, point.velocity_w, point.yaw, point.omega_w,
                       as_dtype(reference.goals, dtype), as_dtype(reference.rate, dtype), out],
                   dtype, position.device)
    return StepErrors(out[:, 0:3], out[:, 3], out[:, 4:7], out[:, 7:10])


def _error_args(errors: StepErrors) -> list:
    dtype = errors.position.dtype
    return [errors.position, as_dtype(errors.yaw, dtype), as_dtype(errors.velocity, dtype),
            as_dtype(errors.omega, dtype)]


def reward_rate(errors: StepErrors, config: ObjectiveConfig) -> torch.Tensor:
    """r/dt (N,) of SPEC.md for the given errors."""
    p = errors.position
    out = torch.empty(p.shape[0], dtype=p.dtype, device=p.device)
    _REWARD.launch(p.shape[0], _error_args(errors) + [config.delta_p,
                                                      int(config.kernel == "linear"), out],
                   p.dtype, p.device)
    return out


def reward_terms(errors: StepErrors, config: ObjectiveConfig) -> torch.Tensor:
    """(N, 4) the terms of r/dt (REWARD_TERMS): 15 exp(-|e_p|^2 / delta_p), -4 |e_psi|,
    -0.05 |e_v|, -0.01 |e_w|; their sum is reward_rate."""
    p = errors.position
    out = torch.empty(p.shape[0], 4, dtype=p.dtype, device=p.device)
    _TERMS.launch(p.shape[0], _error_args(errors) + [config.delta_p,
                                                     int(config.kernel == "linear"), out],
                  p.dtype, p.device)
    return out


def diverged(errors: StepErrors) -> torch.Tensor:
    """(N,) bool: non-finite errors or a position error beyond DIVERGENCE_DISTANCE."""
    p = errors.position
    out = torch.empty(p.shape[0], dtype=torch.bool, device=p.device)
    _DIVERGED.launch(p.shape[0], _error_args(errors) + [DIVERGENCE_DISTANCE, out],
                     p.dtype, p.device)
    return out
