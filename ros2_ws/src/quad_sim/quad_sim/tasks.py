"""Reference trajectories: each goal component (x, y, z, yaw) is A sin(w t + phi) + delta.

Hover is the special case A = 0. Ranges are those of SPEC.md; a task draws amplitude A,
frequency w (rad/s), phase phi (rad) and offset delta (m or rad) uniformly and independently
per component, plus the initial conditions of the vehicle relative to the reference.

g(t), its derivatives and the reference window are evaluated by Warp kernels (one thread per
episode; quad_sim.tasks_kernels; tests/oracle/tasks_torch.py is the eager-torch oracle)."""

import math
from dataclasses import dataclass

import torch

from quad_sim.warp_core import Kernel

HORIZON = 10
"""Number of future reference waypoints (H) every controller sees in 'ff' mode."""
CONTROL_DT = 0.02
"""Control period (s), 50 Hz; the horizon is spaced by it."""
EPISODE_STEPS = 500
"""Control steps per episode (10 s)."""

Range = tuple[float, float]


@dataclass(frozen=True)
class TaskSpec:
    """Uniform ranges of one task; entries are x, y, z (m), then yaw (rad)."""

    name: str
    amplitude: tuple[Range, Range]
    """(position range, yaw range) of A."""
    frequency: tuple[Range, Range]
    """(position range, yaw range) of w, rad/s."""
    phase: Range
    offset: tuple[Range, Range]
    """(position range, yaw range) of delta."""
    init_position_offset: Range
    """Per-axis offset of the tracked point from g(0) at t = 0, m."""
    init_velocity_offset: Range
    """Per-axis initial velocity of the tracked point minus v_d(0) (world), m/s."""
    init_yaw: Range
    init_angular_velocity: Range
    """Per-axis initial body angular velocity, rad/s."""


PI = math.pi
HALF_PI = math.pi / 2
HOVER = TaskSpec(
    name="hover",
    amplitude=((0.0, 0.0), (0.0, 0.0)),
    frequency=((-2.0, 2.0), (-2.0, 2.0)),
    phase=(-PI, PI),
    offset=((-2.0, 2.0), (-PI, PI)),
    init_position_offset=(-2.0, 2.0),
    init_velocity_offset=(0.0, 0.0),
    init_yaw=(-PI, PI),
    init_angular_velocity=(0.0, 0.0),
)
LISSAJOUS = TaskSpec(
    name="lissajous",
    amplitude=((-2.0, 2.0), (-2.0, 2.0)),
    frequency=((-3.0, 3.0), (-2.0, 2.0)),
    phase=(-PI, PI),
    offset=((-2.0, 2.0), (-PI, PI)),
    init_position_offset=(-0.5, 0.5),
    init_velocity_offset=(-0.1, 0.1),
    init_yaw=(-PI, PI),
    init_angular_velocity=(-0.1, 0.1),
)
TASKS = {t.name: t for t in (HOVER, LISSAJOUS)}


def get_task(name: str) -> TaskSpec:
    if name not in TASKS:
        raise ValueError(f"unknown task '{name}': use one of {sorted(TASKS)}")
    return TASKS[name]


def _kernels():
    from quad_sim import tasks_kernels

    return tasks_kernels


_DERIVATIVES = Kernel(lambda: _kernels().derivatives_kernel)
_WINDOW = Kernel(lambda: _kernels().window_kernel)


@dataclass(frozen=True)
class Trajectory:
    """Sinusoidal goals of N episodes; each tensor is (N, 4) over (x, y, z, yaw)."""

    amplitude: torch.Tensor
    frequency: torch.Tensor
    phase: torch.Tensor
    offset: torch.Tensor

    def kernel_args(self) -> dict:
        """The trajectory as the kernels' named arguments."""
        return dict(
            amplitude=self.amplitude, frequency=self.frequency, phase=self.phase, offset=self.offset
        )

    def times(self, t: torch.Tensor | float) -> torch.Tensor:
        """Times t (scalar or (N,)) as an (N,) tensor of this trajectory's dtype and device."""
        t = torch.as_tensor(t, dtype=self.amplitude.dtype, device=self.amplitude.device)
        return t.expand(self.amplitude.shape[0]) if t.dim() == 0 else t

    def derivatives(self, t: torch.Tensor | float, order: int = 0) -> torch.Tensor:
        """g and its time derivatives up to `order` at times t (scalar or (N,)): (N, order+1, 4).

        d^n/dt^n [A sin(w t + phi)] = A w^n sin(w t + phi + n pi/2)."""
        t = self.times(t)
        a = self.amplitude
        out = torch.empty(a.shape[0], order + 1, 4, dtype=a.dtype, device=a.device)
        _DERIVATIVES.launch(
            a.shape[0], a.dtype, a.device, **self.kernel_args(), t=t, order=int(order), out=out
        )
        return out

    def at(self, t: torch.Tensor | float) -> torch.Tensor:
        """g(t) (N, 4)."""
        return self.derivatives(t, 0)[:, 0]

    def window(
        self, t: torch.Tensor | float, horizon: int = HORIZON, dt: float = CONTROL_DT
    ) -> "ReferenceWindow":
        """What a controller sees at time t: g(t + k dt) for k = 0..horizon, and g'(t)."""
        t = self.times(t)
        a = self.amplitude
        n = a.shape[0]
        goals = torch.empty(n, horizon + 1, 4, dtype=a.dtype, device=a.device)
        rate = torch.empty(n, 4, dtype=a.dtype, device=a.device)
        _WINDOW.launch(
            n,
            a.dtype,
            a.device,
            **self.kernel_args(),
            t=t,
            horizon=int(horizon),
            dt=float(dt),
            goals=goals,
            rate=rate,
        )
        return ReferenceWindow(goals, rate)

    def index(self, idx) -> "Trajectory":
        return Trajectory(
            self.amplitude[idx], self.frequency[idx], self.phase[idx], self.offset[idx]
        )


@dataclass(frozen=True)
class ReferenceWindow:
    """The reference information given to every controller at one control step."""

    goals: torch.Tensor
    """(N, H+1, 4): g(t + k dt) for k = 0..H; (x, y, z) in m (world), yaw in rad."""
    rate: torch.Tensor
    """(N, 4): g'(t) = (v_d in m/s, world; yaw rate in rad/s)."""

    @property
    def position(self) -> torch.Tensor:
        """(N, 3) p_d(t)."""
        return self.goals[:, 0, :3]

    @property
    def yaw(self) -> torch.Tensor:
        """(N,) psi_d(t)."""
        return self.goals[:, 0, 3]

    @property
    def velocity(self) -> torch.Tensor:
        """(N, 3) v_d(t)."""
        return self.rate[:, :3]

    @property
    def yaw_rate(self) -> torch.Tensor:
        """(N,) psi_d'(t)."""
        return self.rate[:, 3]

    @property
    def horizon(self) -> int:
        return self.goals.shape[1] - 1
