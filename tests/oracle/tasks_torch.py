"""Test oracle: the former eager-torch reference g(t) of quad_sim.tasks.Trajectory (not a
production path)."""

import torch

from quad_sim.tasks import CONTROL_DT, HORIZON, PI, ReferenceWindow, Trajectory


def derivatives(traj: Trajectory, t, order: int = 0) -> torch.Tensor:
    """g and its time derivatives up to `order` at times t: (N, order+1, 4);
    d^n/dt^n [A sin(w t + phi)] = A w^n sin(w t + phi + n pi/2)."""
    t = traj.times(t).view(-1, 1, 1)
    n = torch.arange(order + 1, dtype=t.dtype, device=t.device).view(1, -1, 1)
    w = traj.frequency[:, None, :]
    out = (
        traj.amplitude[:, None, :]
        * w.pow(n)
        * torch.sin(w * t + traj.phase[:, None, :] + n * (PI / 2))
    )
    return torch.cat((out[:, :1] + traj.offset[:, None, :], out[:, 1:]), 1)


def window(traj: Trajectory, t, horizon: int = HORIZON, dt: float = CONTROL_DT):
    """g(t + k dt) for k = 0..horizon, and g'(t)."""
    t = traj.times(t)
    times = t[:, None] + torch.arange(horizon + 1, dtype=t.dtype, device=t.device) * dt
    goals = (
        traj.amplitude[:, None]
        * torch.sin(traj.frequency[:, None] * times[..., None] + traj.phase[:, None])
        + traj.offset[:, None]
    )
    return ReferenceWindow(goals, derivatives(traj, t, 1)[:, 1])


def at(traj: Trajectory, t) -> torch.Tensor:
    """g(t) (N, 4), differentiable by torch autograd (the kernels are not)."""
    return derivatives(traj, t, 0)[:, 0]
