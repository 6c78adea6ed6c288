"""What the RL environments simulate and observe (EnvConfig) and the δ_p curriculum they follow
(CurriculumConfig): frozen, validated dataclasses, the `env` part of a training config
(training/train_config.py). training/vec_env.py runs them."""

import dataclasses
import math
from dataclasses import dataclass, field

from quad_eval.objective import ObjectiveConfig
from quad_rl.observation import ObservationLayout
from quad_sim.dynamics import DynamicsConfig
from quad_sim.tasks import EPISODE_STEPS, get_task
from quad_sim.vehicles import load_vehicle


@dataclass(frozen=True)
class CurriculumConfig:
    """δ_p schedule: initial * 0.5^floor(steps / halve_every), floored at final."""

    initial: float = 0.8
    """δ_p at the start of training (m^2 with the squared kernel)."""
    final: float = 0.1
    """Floor of δ_p; evaluation and GC tuning use 0.1."""
    halve_every: float = 50e6
    """Environment steps (summed over environments) between halvings."""

    def __post_init__(self):
        if not (0 < self.final <= self.initial) or self.halve_every <= 0:
            raise ValueError(f"bad δ_p curriculum {self}")

    def delta_p(self, env_steps: int) -> float:
        return max(self.final, self.initial * 0.5 ** math.floor(env_steps / self.halve_every))


@dataclass(frozen=True)
class EnvConfig:
    """What the environments simulate and what the policy observes."""

    vehicle: str = "quadrotor"
    """'quadrotor', 'aerial_manipulator' or a vehicle YAML."""
    task: str = "lissajous"
    """'lissajous' or 'hover'."""
    dynamics: str = "simple"
    """'simple' or 'realistic'."""
    dr_level: float = 0.0
    """Domain randomisation p: mass, inertia, T/W scaled by U[1-p, 1+p] per episode."""
    obs_mode: str = "ff"
    """'ff' (horizon of 10 future goals) or 'none'."""
    observe: str | None = None
    """Observed point 'ee' or 'com'; None = 'ee' on a manipulator, 'com' on a quadrotor (the
    same point there). The reward always scores the task's tracked point: the end-effector of
    a manipulator, the COM of a quadrotor."""
    episode_steps: int = EPISODE_STEPS
    """Control steps per episode (500 = 10 s)."""
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    kernel: str = "squared"
    """Position kernel of the objective ('squared' or 'linear')."""
    gamma: float = 0.99
    """Discount used to value the failure score on divergence (the PPO gamma)."""
    stagger_first_episode: bool = True

    def __post_init__(self):
        get_task(self.task)
        DynamicsConfig(model=self.dynamics)
        _ = self.layout  # validates mode and point
        ObjectiveConfig(kernel=self.kernel)
        if not 0.0 <= self.dr_level < 1.0:
            raise ValueError(f"dr_level must be in [0, 1), got {self.dr_level}")
        if self.episode_steps < 1:
            raise ValueError("episode_steps must be >= 1")

    @property
    def layout(self) -> ObservationLayout:
        point = self.observe
        if point is None:
            point = "ee" if load_vehicle(self.vehicle).is_manipulator else "com"
        return ObservationLayout(self.obs_mode, point)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)
