"""Named RL training configurations: one per model of SPEC.md, times a schedule.

Model names (the SPEC tag, then the variant, then the vehicle):

    RL-Opt-{Liss,Hover}-{FF,None}[-EE|-COM][-DR20|-DR40][-Realistic]_{quadrotor,aerial_manipulator}

-EE / -COM (observed point) only for the aerial manipulator (default -EE); DR0 and Simple are the
defaults and carry no suffix. Examples: ``RL-Opt-Liss-FF_quadrotor``,
``RL-Opt-Hover-None-COM_aerial_manipulator``, ``RL-Opt-Liss-FF-DR20_quadrotor``.

Schedules:

* ``paper``: the authors' setup: 4096 envs x 64 steps x 750 updates (~197 M steps), 3x256 ELU
  actor and critic, lr 5e-4 adaptive (KL 0.01), clip 0.2, 5 epochs, 4 mini-batches, γ 0.99,
  λ 0.95, δ_p 0.8 halved every 50 M steps.
* ``cpu``: the 2-CPU-core recipe (see docs/notes/issue-4.md for what it trades): fewer envs,
  shorter rollouts, a narrower network, a compressed δ_p schedule, a wall-clock budget.
"""

import dataclasses
import math
import re
from dataclasses import dataclass, field

from training.vec_env import CurriculumConfig, EnvConfig

VEHICLES = {"quadrotor": "quadrotor", "aerial_manipulator": "aerial_manipulator"}
TASKS = {"Liss": "lissajous", "Hover": "hover"}
REFS = {"FF": "ff", "None": "none"}
NAME_RE = re.compile(
    r"^RL-Opt-(?P<task>Liss|Hover)-(?P<ref>FF|None)(?:-(?P<point>EE|COM))?(?:-DR(?P<dr>20|40|0))?"
    r"(?:-(?P<dyn>Realistic|Simple))?_(?P<vehicle>quadrotor|aerial_manipulator)$"
)


@dataclass(frozen=True)
class PPOConfig:
    """rsl_rl PPO and network settings (defaults: the authors')."""

    hidden_dims: tuple[int, ...] = (256, 256, 256)
    activation: str = "elu"
    obs_normalization: bool = True
    init_std: float = 1.0
    """Initial action standard deviation (actions are in [-1, 1])."""
    std_type: str = "scalar"
    """How rsl_rl parameterises the state-independent action std: 'scalar' or 'log'."""
    min_std: float = 0.0
    """Floor of the action std (0: none): keeps the exploration noise from collapsing."""
    max_std: float = 1e6
    """Ceiling of the action std: keeps an entropy bonus from inflating the noise."""
    learning_rate: float = 5e-4
    schedule: str = "adaptive"
    desired_kl: float = 0.01
    clip_param: float = 0.2
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    gamma: float = 0.99
    lam: float = 0.95
    entropy_coef: float = 0.01
    value_loss_coef: float = 1.0
    hover_init: bool = False
    """Start the actor at hover: last layer scaled by 0.01 and its thrust bias set to the
    nominal hover action (a0 = 2 / (T/W) - 1), so the first rollouts hover instead of climbing
    away at 1.5 g."""
    use_clipped_value_loss: bool = True
    """rsl_rl's PPO2-style value clipping (±clip_param per update): with returns of O(100)
    (the failure score) it makes the critic crawl, so the CPU recipe turns it off."""
    max_grad_norm: float = 1.0

    def __post_init__(self):
        if self.std_type not in ("scalar", "log"):
            raise ValueError(f"ppo 'std_type' must be 'scalar' or 'log', got {self.std_type!r}")
        if not (0.0 <= self.min_std < self.init_std <= self.max_std):
            raise ValueError(f"ppo action std must satisfy 0 <= min_std < init_std <= max_std, "
                             f"got {self.min_std}, {self.init_std}, {self.max_std}")
        for name in ("learning_rate", "desired_kl", "clip_param"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ppo '{name}' must be positive, got {getattr(self, name)!r}")
        if self.entropy_coef < 0:
            raise ValueError(f"ppo 'entropy_coef' must be >= 0, got {self.entropy_coef!r}")
        if self.num_learning_epochs < 1 or self.num_mini_batches < 1 or not self.hidden_dims:
            raise ValueError("ppo needs >= 1 epoch, >= 1 mini-batch and >= 1 hidden layer")


@dataclass(frozen=True)
class ScheduleConfig:
    num_envs: int = 4096
    num_steps_per_env: int = 64
    max_iterations: int = 750
    time_budget_s: float | None = None
    """Stop after this much training wall-clock time (collection + updates), if set."""
    save_every: int = 50
    """Checkpoint every this many iterations (and at the end)."""
    save_every_s: float | None = None
    """Also checkpoint when this much training time has passed since the last one."""
    val_every_s: float | None = None
    """Score the current policy on `val_episodes` validation episodes (purpose 'val') whenever
    this much training time has passed (and at the end); the best one is what gets exported."""
    val_episodes: int = 200

    def __post_init__(self):
        for name in ("num_envs", "num_steps_per_env", "max_iterations", "save_every",
                     "val_episodes"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"schedule '{name}' must be an integer >= 1, got {value!r}")
        for name in ("time_budget_s", "save_every_s", "val_every_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"schedule '{name}' must be a positive number of seconds, "
                                 f"got {value!r}")


@dataclass(frozen=True)
class TrainConfig:
    name: str
    env: EnvConfig
    ppo: PPOConfig = field(default_factory=PPOConfig)
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)
    schedule_name: str = "paper"

    @property
    def steps_per_iteration(self) -> int:
        return self.schedule.num_envs * self.schedule.num_steps_per_env

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


PAPER_PPO = PPOConfig()
PAPER_SCHEDULE = ScheduleConfig()
CPU_PPO = PPOConfig(
    hidden_dims=(128, 128),
    num_learning_epochs=4,
    num_mini_batches=4,
    init_std=0.5,
    max_std=1.0,
    entropy_coef=0.005,
    hover_init=True,
    use_clipped_value_loss=False,
)
"""The CPU recipe, variant B of bench/results/rl_sweep.md (chosen on 'val' episodes): an entropy
bonus of 0.005 keeps the action noise from collapsing (the former recipe's std fell from 0.3 to
0.015 while the adaptive learning rate sank to its floor), a ceiling of 1.0 keeps the bonus from
inflating it (std 0.5 -> 1.76 in 25 min without one), init std 0.5."""
CPU_SCHEDULE = ScheduleConfig(
    num_envs=1024,
    num_steps_per_env=32,
    max_iterations=100_000,
    time_budget_s=15 * 60,
    save_every=10_000,
    save_every_s=60.0,
    val_every_s=60.0,
    val_episodes=200,
)
CPU_CURRICULUM = CurriculumConfig(initial=0.8, final=0.1, halve_every=5e6)
"""δ_p 0.8 -> 0.1 over the first 15 M steps (halved every 5 M), i.e. within the first ~6-8 minutes
of the 15-minute budget on 2 cores (the paper halves every 50 M of 200 M steps)."""
SCHEDULES = {
    "paper": (PAPER_PPO, PAPER_SCHEDULE, None),
    "cpu": (CPU_PPO, CPU_SCHEDULE, CPU_CURRICULUM),
}


def parse_model_name(name: str) -> EnvConfig:
    m = NAME_RE.match(name)
    if m is None:
        raise ValueError(
            f"unknown RL config '{name}'; expected e.g. {example_names()[:4]} "
            "(pattern RL-Opt-{Liss,Hover}-{FF,None}[-EE|-COM][-DR20|-DR40][-Realistic]_<vehicle>)"
        )
    vehicle = m["vehicle"]
    if m["point"] and vehicle != "aerial_manipulator":
        raise ValueError(f"'{name}': -EE/-COM only applies to the aerial manipulator")
    return EnvConfig(
        vehicle=VEHICLES[vehicle],
        task=TASKS[m["task"]],
        obs_mode=REFS[m["ref"]],
        observe=m["point"].lower() if m["point"] else None,
        dr_level=int(m["dr"] or 0) / 100,
        dynamics=(m["dyn"] or "Simple").lower(),
    )


def get_config(name: str, schedule: str = "cpu", **overrides) -> TrainConfig:
    """The config NAME under SCHEDULE ('paper' | 'cpu'); overrides replace schedule fields."""
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule must be one of {sorted(SCHEDULES)}, got '{schedule}'")
    env = parse_model_name(name)
    ppo, sched, curriculum = SCHEDULES[schedule]
    if curriculum is not None:
        env = dataclasses.replace(env, curriculum=curriculum)
    env = dataclasses.replace(env, gamma=ppo.gamma)
    sched_over = {k: v for k, v in overrides.items() if v is not None and hasattr(sched, k)}
    ppo_over = {k: v for k, v in overrides.items() if v is not None and hasattr(ppo, k)}
    unknown = (
        set(k for k, v in overrides.items() if v is not None) - set(sched_over) - set(ppo_over)
    )
    if unknown:
        raise ValueError(f"unknown config override(s) {sorted(unknown)}")
    return TrainConfig(
        name=name,
        env=env,
        ppo=dataclasses.replace(ppo, **ppo_over),
        schedule=dataclasses.replace(sched, **sched_over),
        schedule_name=schedule,
    )


def config_from_dict(data: dict) -> TrainConfig:
    """Inverse of TrainConfig.to_dict (e.g. from a checkpoint)."""
    env = dict(data["env"])
    env["curriculum"] = CurriculumConfig(**env["curriculum"])
    ppo = dict(data["ppo"])
    ppo["hidden_dims"] = tuple(ppo["hidden_dims"])
    return TrainConfig(
        name=data["name"],
        env=EnvConfig(**env),
        ppo=PPOConfig(**ppo),
        schedule=ScheduleConfig(**data["schedule"]),
        schedule_name=data["schedule_name"],
    )


def example_names() -> list[str]:
    """Every named model of SPEC.md's experiments."""
    names = []
    for vehicle in VEHICLES:
        points = ["-EE", "-COM"] if vehicle == "aerial_manipulator" else [""]
        for task in TASKS:
            for ref in REFS:
                for point in points:
                    names.append(f"RL-Opt-{task}-{ref}{point}_{vehicle}")
    for variant in ("-DR20", "-DR40", "-Realistic", "-DR20-Realistic"):
        names.append(f"RL-Opt-Liss-FF{variant}_quadrotor")
    return names
