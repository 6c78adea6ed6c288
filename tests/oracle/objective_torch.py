"""The objective of SPEC.md, identical for RL training, GC tuning and evaluation (pure torch).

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

from quad_sim.rotation import wrap_angle
from quad_sim.state import PointState
from quad_sim.tasks import ReferenceWindow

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


def tracking_errors(point: PointState, reference: ReferenceWindow) -> StepErrors:
    omega_d = torch.zeros_like(point.omega_w)
    omega_d[:, 2] = reference.yaw_rate
    return StepErrors(
        position=point.position_w - reference.position,
        yaw=wrap_angle(point.yaw - reference.yaw),
        velocity=point.velocity_w - reference.velocity,
        omega=point.omega_w - omega_d,
    )


def reward_rate(errors: StepErrors, config: ObjectiveConfig) -> torch.Tensor:
    """r/dt (N,) of SPEC.md for the given errors."""
    sq = errors.position.square().sum(1)
    kernel = sq if config.kernel == "squared" else sq.sqrt()
    return (
        MAX_REWARD * torch.exp(-kernel / config.delta_p)
        - 4.0 * errors.yaw.abs()
        - 0.05 * errors.velocity.norm(dim=1)
        - 0.01 * errors.omega.norm(dim=1)
    )


def diverged(errors: StepErrors) -> torch.Tensor:
    """(N,) bool: non-finite errors or a position error beyond DIVERGENCE_DISTANCE."""
    finite = torch.isfinite(errors.position).all(1) & torch.isfinite(errors.velocity).all(1)
    finite &= torch.isfinite(errors.omega).all(1) & torch.isfinite(errors.yaw)
    return ~finite | (errors.position.norm(dim=1) > DIVERGENCE_DISTANCE)
