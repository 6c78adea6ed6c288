"""The one controller interface shared by every controller (GC, RL) in batched rollouts and
in the ROS nodes: `reset(mask)` and `act(observation) -> wrench`."""

from dataclasses import dataclass
from typing import Protocol

import torch

from quad_sim.state import PointState, State, point_state
from quad_sim.tasks import ReferenceWindow


@dataclass(frozen=True)
class Observation:
    """Everything a controller may read at one control step (N vehicles)."""

    state: State
    """COM state (world position/velocity, attitude, body rates)."""
    com: PointState
    """COM kinematics (world frame)."""
    ee: PointState
    """End-effector kinematics (world frame); equals `com` for a plain quadrotor."""
    reference: ReferenceWindow
    """Reference of the tracked point (end-effector for a manipulator): g(t + k dt), g'(t)."""
    time: torch.Tensor
    """(N,) time since the episode start, s."""


def observe(
    state: State, ee_offset_b: torch.Tensor, reference: ReferenceWindow, time: torch.Tensor
) -> Observation:
    com = point_state(state, torch.zeros_like(ee_offset_b))
    ee = point_state(state, ee_offset_b) if bool(ee_offset_b.abs().sum() > 0) else com
    return Observation(state, com, ee, reference, time)


class Controller(Protocol):
    """A batched controller. Implementations hold constants and their own per-vehicle memory
    (integrators, filters) as tensors with a leading dimension N."""

    def reset(self, mask: torch.Tensor) -> None:
        """Forget the memory of the vehicles where mask (N,) is True (new episode)."""

    def act(self, observation: Observation) -> torch.Tensor:
        """Wrench command (N, 4): [collective thrust N, Mx, My, Mz N m], body frame."""
