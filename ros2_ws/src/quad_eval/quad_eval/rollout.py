"""Batched closed-loop rollouts: any controller, task, vehicle, dynamics and DR level.

Physics at 100 Hz, control at 50 Hz (each command held for two physics steps). At control step
k (t_k = k * 0.02 s) the controller observes the state and the reference window at t_k; the
step is scored on the state after the command has acted, at t_{k+1}, against g(t_{k+1}).
On sinusoidal references a control step is two kernel launches around the controller
(quad_eval.closed_loop) plus the metrics; a ball task's goal sequence takes the separate ones."""

from dataclasses import dataclass, field

import torch

from quad_eval.closed_loop import observe_window, step_and_score
from quad_eval.metrics import EpisodeAccumulator, EpisodeMetrics
from quad_eval.objective import ObjectiveConfig, tracking_errors
from quad_sim.control_interface import Controller, observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import EpisodeBatch
from quad_sim.state import State, point_state
from quad_sim.tasks import CONTROL_DT, EPISODE_STEPS, HORIZON, Trajectory
from quad_sim.vehicles import VehicleParams


@dataclass(frozen=True)
class RolloutConfig:
    vehicle: VehicleParams
    dynamics: DynamicsConfig = field(default_factory=DynamicsConfig)
    dr_level: float = 0.0
    """Domain randomisation level p (mass, inertia, T/W scaled by U[1-p, 1+p])."""
    objective: ObjectiveConfig = field(default_factory=ObjectiveConfig)
    steps: int = EPISODE_STEPS
    """Control steps per episode."""
    control_dt: float = CONTROL_DT
    horizon: int = HORIZON
    track: str | None = None
    """Tracked point: 'ee' or 'com'; None = VehicleParams.default_point."""
    keep_history: bool = False
    """Keep per-step errors (for error-over-time figures)."""
    also_delta_p: tuple = ()
    """Also score every episode at these position tolerances (metrics.reward_at)."""
    keep_terms: bool = False
    """Also keep each term of the reward per episode, at every tolerance (metrics.reward_terms)."""

    @property
    def physics_per_control(self) -> int:
        n = round(self.control_dt / self.dynamics.dt)
        if n < 1 or abs(n * self.dynamics.dt - self.control_dt) > 1e-9:
            raise ValueError("control_dt must be a whole multiple of the physics dt")
        return n

    def tracked_offset(self, plant_offset: torch.Tensor) -> torch.Tensor:
        point = self.vehicle.tracked_point(self.track)
        return plant_offset if point == "ee" else torch.zeros_like(plant_offset)


@dataclass(frozen=True)
class RolloutResult:
    metrics: EpisodeMetrics
    final_state: State


def rollout(
    controller: Controller,
    episodes: EpisodeBatch,
    config: RolloutConfig,
    progress=None,
    observer=None,
) -> RolloutResult:
    """Run N episodes in closed loop; `progress` is an optional callable(step, steps).

    `observer`, optional, is called as observer(k, t, point) after control step k with the
    time t_{k+1} (s) and the tracked point's PointState (world frame) at that time (e.g. for
    the catch test of quad_eval.ball)."""
    plant = episodes.plant(config.vehicle, config.dr_level)
    offset = config.tracked_offset(plant.ee_offset_b)
    state = episodes.initial_state(plant, track_ee=bool(offset.abs().sum() > 0))
    traj = episodes.trajectory
    n, dtype, device = episodes.num, state.position_w.dtype, state.position_w.device
    controller.reset(torch.ones(n, dtype=torch.bool, device=device))
    acc = EpisodeAccumulator(
        n,
        config.objective,
        config.keep_history,
        device=device,
        also_delta_p=config.also_delta_p,
        keep_terms=config.keep_terms,
    )
    substeps = config.physics_per_control
    fused = isinstance(traj, Trajectory)  # sinusoids: the fused kernels
    with_ee = bool(plant.ee_offset_b.abs().sum() > 0)
    dt = config.control_dt
    for k in range(config.steps):
        t = torch.full((n,), k * dt, dtype=dtype, device=device)
        if fused:
            observation = observe_window(
                state, plant.ee_offset_b, traj, t, config.horizon, dt, with_ee
            )
        else:
            observation = observe(state, plant.ee_offset_b, traj.window(t, config.horizon, dt), t)
        command = controller.act(observation)
        if fused:
            state, point, errors = step_and_score(
                plant, state, command, config.dynamics, substeps, traj, t + dt, offset
            )
        else:
            state = step(plant, state, command, config.dynamics, substeps)
            point = point_state(state, offset)
            errors = tracking_errors(point, traj.window(t + dt, 0, dt))
        acc.add(errors, state.failed)
        if observer is not None:
            observer(k, (k + 1) * dt, point)
        if progress is not None:
            progress(k + 1, config.steps)
    return RolloutResult(acc.result(), state)
