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
* ``cpu``: the 2-CPU-core recipe (docs/training.md says what it trades): fewer envs,
  shorter rollouts, a narrower network, a compressed δ_p schedule, a wall-clock budget.

The config dataclasses: training/train_config.py (PPOConfig, ScheduleConfig, TrainConfig) and
training/env_config.py (EnvConfig, CurriculumConfig).
"""

import dataclasses
import re

from training.env_config import CurriculumConfig, EnvConfig
from training.train_config import PPOConfig, ScheduleConfig, TrainConfig, apply_overrides

VEHICLES = {"quadrotor": "quadrotor", "aerial_manipulator": "aerial_manipulator"}
TASKS = {"Liss": "lissajous", "Hover": "hover"}
REFS = {"FF": "ff", "None": "none"}
NAME_RE = re.compile(
    r"^RL-Opt-(?P<task>Liss|Hover)-(?P<ref>FF|None)(?:-(?P<point>EE|COM))?(?:-DR(?P<dr>20|40|0))?"
    r"(?:-(?P<dyn>Realistic|Simple))?_(?P<vehicle>quadrotor|aerial_manipulator)$"
)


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
    """The config NAME under SCHEDULE ('paper' | 'cpu'); overrides (None: keep) replace
    PPOConfig or ScheduleConfig fields (PPOConfig.schedule only through apply_overrides)."""
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule must be one of {sorted(SCHEDULES)}, got '{schedule}'")
    env = parse_model_name(name)
    ppo, sched, curriculum = SCHEDULES[schedule]
    if curriculum is not None:
        env = dataclasses.replace(env, curriculum=curriculum)
    given = {k: v for k, v in overrides.items() if v is not None}
    ppo_fields = {f.name for f in dataclasses.fields(PPOConfig)}
    sched_fields = {f.name for f in dataclasses.fields(ScheduleConfig)}
    unknown = set(given) - ppo_fields - sched_fields
    if unknown:
        raise ValueError(f"unknown config override(s) {sorted(unknown)}")
    base = TrainConfig(name=name, env=env, ppo=ppo, schedule=sched, schedule_name=schedule)
    return apply_overrides(
        base,
        ppo={k: v for k, v in given.items() if k in ppo_fields},
        schedule={k: v for k, v in given.items() if k in sched_fields},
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
