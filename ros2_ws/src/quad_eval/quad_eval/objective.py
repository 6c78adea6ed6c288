"""The objective of SPEC.md, identical for RL training, GC tuning and evaluation (Warp kernels
on torch tensors, quad_eval.objective_kernels; tests/oracle/objective_torch.py is the eager-torch
oracle).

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

import torch

from quad_sim.state import PointState
from quad_sim.tasks import ReferenceWindow
from quad_sim.warp_core import Kernel, as_dtype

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


def _kernels():
    from quad_eval import objective_kernels

    return objective_kernels


_ERRORS = Kernel(lambda: _kernels().errors_kernel)
_REWARD = Kernel(lambda: _kernels().reward_kernel)
_TERMS = Kernel(lambda: _kernels().terms_kernel)
_DIVERGED = Kernel(lambda: _kernels().diverged_kernel)
_ACCUMULATE = Kernel(lambda: _kernels().accumulate_kernel)

REWARD_TERMS = ("tracking", "yaw", "velocity", "rate")
"""The terms of r/dt, in reward_terms' column order."""


def tracking_errors(point: PointState, reference: ReferenceWindow) -> StepErrors:
    position = point.position_w
    n, dtype = position.shape[0], position.dtype
    out = torch.empty(n, 10, dtype=dtype, device=position.device)
    _ERRORS.launch(
        n,
        dtype,
        position.device,
        position=position,
        velocity=point.velocity_w,
        yaw=point.yaw,
        omega=point.omega_w,
        goals=as_dtype(reference.goals, dtype),
        rate=as_dtype(reference.rate, dtype),
        out=out,
    )
    return StepErrors(out[:, 0:3], out[:, 3], out[:, 4:7], out[:, 7:10])


def _error_args(errors: StepErrors) -> dict:
    dtype = errors.position.dtype
    return dict(
        position=errors.position,
        yaw=as_dtype(errors.yaw, dtype),
        velocity=as_dtype(errors.velocity, dtype),
        omega=as_dtype(errors.omega, dtype),
    )


def _score(kernel, errors: StepErrors, config: ObjectiveConfig, *columns: int) -> torch.Tensor:
    """(N, *COLUMNS) filled by KERNEL (the reward rate or its terms) from ERRORS under CONFIG."""
    p = errors.position
    out = torch.empty(p.shape[0], *columns, dtype=p.dtype, device=p.device)
    kernel.launch(
        p.shape[0],
        p.dtype,
        p.device,
        **_error_args(errors),
        delta_p=config.delta_p,
        linear=int(config.kernel == "linear"),
        out=out,
    )
    return out


def reward_rate(errors: StepErrors, config: ObjectiveConfig) -> torch.Tensor:
    """r/dt (N,) of SPEC.md for the given errors."""
    return _score(_REWARD, errors, config)


def reward_terms(errors: StepErrors, config: ObjectiveConfig) -> torch.Tensor:
    """(N, 4) the terms of r/dt (REWARD_TERMS): 15 exp(-|e_p|^2 / delta_p), -4 |e_psi|,
    -0.05 |e_v|, -0.01 |e_w|; their sum is reward_rate."""
    return _score(_TERMS, errors, config, 4)


def diverged(errors: StepErrors) -> torch.Tensor:
    """(N,) bool: non-finite errors or a position error beyond DIVERGENCE_DISTANCE."""
    p = errors.position
    out = torch.empty(p.shape[0], dtype=torch.bool, device=p.device)
    _DIVERGED.launch(
        p.shape[0], p.dtype, p.device, **_error_args(errors), limit=DIVERGENCE_DISTANCE, out=out
    )
    return out


def accumulate_step(
    errors: StepErrors,
    failed_state: torch.Tensor | None,
    config: ObjectiveConfig,
    step: int,
    sums: dict,
) -> torch.Tensor:
    """One control step of per-episode scoring in one launch (quad_eval.metrics'
    EpisodeAccumulator): divergence (or failed_state), the reward r/dt (FAILURE_STEP_REWARD
    from the failure on), the flown steps' squared errors. sums: float64 (N,) 'reward_sum',
    'pos_sq_sum', 'yaw_sq_sum', 'flown', bool 'failed' and int64 'failed_step', updated in
    place. Returns the step's reward (N,) float64."""
    p = errors.position
    n, dtype = p.shape[0], p.dtype
    reward = torch.empty(n, dtype=torch.float64, device=p.device)
    _ACCUMULATE.launch(
        n,
        dtype,
        p.device,
        **_error_args(errors),
        failed_state=sums["failed"] if failed_state is None else failed_state,
        with_state=int(failed_state is not None),
        limit=DIVERGENCE_DISTANCE,
        delta_p=config.delta_p,
        linear=int(config.kernel == "linear"),
        step=int(step),
        failure_reward=FAILURE_STEP_REWARD,
        **sums,
        reward=reward,
    )
    return reward
