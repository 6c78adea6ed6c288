"""rsl_rl VecEnv over the batched simulator, the tasks and the objective (one copy of each).

One environment = one vehicle flying one training episode (purpose='train', drawn from a
running episode counter, so every episode of a run is different and reproducible from the seed).

Per step (one control period, 0.02 s): the action a in [-1, 1]^4 is clipped and scaled with the
nominal vehicle (quad_rl.action), held for two physics steps (quad_sim.dynamics.step), and the
step is scored with quad_eval.objective at t + dt, exactly as in quad_eval.rollout:

* reward      = reward_rate(errors, delta_p) * dt                       (flying)
* reward      = FAILURE_STEP_REWARD * dt * (1 - gamma^R) / (1 - gamma)   (on divergence; R = steps
                left in the episode): the discounted value of the failure score the evaluation
                metric gives every remaining step, so crashing never beats flying badly.
* terminated  = diverged (non-finite, or > 10 m from the goal): a true terminal (not bootstrapped)
* time_outs   = the episode reached its length: reported in extras["time_outs"] (bootstrapped)

Done environments are reset in place (masks / index_copy, no Python loop over environments).
The first episode of each environment gets a random length (``stagger_first_episode``), so the
time-outs of a run do not all fall on the same step. δ_p follows the curriculum of SPEC.md:
0.8, halved every 50 M environment steps (all environments together), floored at 0.1.

What the environments simulate and the curriculum: training/env_config.py.
"""

import dataclasses

import torch
from tensordict import TensorDict

from quad_eval.closed_loop import step_and_score
from quad_eval.objective import (
    FAILURE_STEP_REWARD,
    ObjectiveConfig,
    diverged,
    reward_rate,
)
from quad_rl.action import NUM_ACTIONS, ActionScaling
from quad_rl.observation import observation_at
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.state import Plant, State
from quad_sim.tasks import CONTROL_DT, HORIZON, Trajectory
from quad_sim.vehicles import load_vehicle
from training.env_config import EnvConfig

try:  # the abstract base class of the installed rsl-rl-lib (5.x)
    from rsl_rl.env import VecEnv as _VecEnvBase
except ImportError:  # pragma: no cover - rsl_rl is a training dependency
    _VecEnvBase = object


class QuadTrackingEnv(_VecEnvBase):
    """Batched quadrotor tracking environments (rsl_rl VecEnv contract).

    Observations are a TensorDict {"policy": (num_envs, obs_size) float32}; actor and critic
    both read the "policy" group."""

    def __init__(self, cfg: EnvConfig, num_envs: int, seed: int = 0, device="cpu"):
        self.cfg = cfg
        self.num_envs = int(num_envs)
        self.num_actions = NUM_ACTIONS
        self.max_episode_length = cfg.episode_steps
        self.device = torch.device(device)
        self.seed = int(seed)
        self.dtype = torch.float32
        self.vehicle = load_vehicle(cfg.vehicle)
        self.layout = cfg.layout
        self.scaling = ActionScaling.for_vehicle(self.vehicle)
        self.dynamics = DynamicsConfig(model=cfg.dynamics)
        self.substeps = round(CONTROL_DT / self.dynamics.dt)
        self.control_dt = CONTROL_DT
        self.ee_offset_b = torch.tensor(
            self.vehicle.ee_offset, dtype=self.dtype, device=self.device
        )
        self.tracked_offset_b = (
            self.ee_offset_b
        )  # the task's tracked point (EE, or COM = zero offset)
        self.total_env_steps = 0
        """Environment steps so far, summed over environments (drives the δ_p curriculum)."""
        self.episodes_started = 0
        """Running episode counter: the next training episode index."""
        self._stagger = torch.Generator().manual_seed(self.seed)
        all_envs = torch.arange(self.num_envs, device=self.device)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.time_limit = torch.full_like(self.episode_length_buf, cfg.episode_steps)
        self._reset_envs(all_envs, first=True)
        self._obs = self._observe()

    # --- contract -------------------------------------------------------------------------------
    @property
    def obs_size(self) -> int:
        return self.layout.size

    @property
    def delta_p(self) -> float:
        return self.cfg.curriculum.delta_p(self.total_env_steps)

    def get_observations(self) -> TensorDict:
        return TensorDict({"policy": self._obs}, batch_size=[self.num_envs], device=self.device)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Advance every environment by one control step.

        Returns obs (TensorDict, after auto-reset for done envs), rewards (num_envs,) float32,
        dones (num_envs,) bool (terminated or timed out) and extras with "time_outs" (num_envs,)
        bool and "log" / "episode" scalars."""
        delta_p = self.delta_p
        wrench = self.scaling.to_wrench(actions.to(device=self.device, dtype=self.dtype))
        self.episode_length_buf += 1
        t = self.episode_length_buf.to(self.dtype) * self.control_dt
        # physics, the tracked point and its errors at t: one launch (quad_eval.closed_loop)
        self.sim, _, errors = step_and_score(
            self.plant,
            self.sim,
            wrench,
            self.dynamics,
            self.substeps,
            self.traj,
            t,
            self.tracked_offset_b,
        )
        sim = self.sim
        rate = reward_rate(errors, ObjectiveConfig(delta_p=delta_p, kernel=self.cfg.kernel))
        failed = diverged(errors) | sim.failed
        remaining = (self.time_limit - self.episode_length_buf + 1).to(self.dtype)
        g = self.cfg.gamma
        penalty = FAILURE_STEP_REWARD * self.control_dt * (1 - g**remaining) / (1 - g)
        rewards = torch.where(failed, penalty, rate * self.control_dt)
        time_outs = (self.episode_length_buf >= self.time_limit) & ~failed
        dones = failed | time_outs

        # per-episode score as the evaluation metric counts it (failure -> -100 for the rest)
        flown_rate = torch.where(failed, torch.zeros_like(rate), rate)
        self._rate_sum += flown_rate
        fail_fill = torch.where(failed, FAILURE_STEP_REWARD * remaining, torch.zeros_like(rate))
        episode_avg = (self._rate_sum + fail_fill) / self.time_limit.to(self.dtype)
        # every finished episode (the staggered first ones scored over their length); integer
        # ids + index_select: CPU boolean-mask indexing costs ~1.6 ms per call at N = 4096
        done_ids = dones.nonzero().squeeze(1)
        flying_ids = (~failed).nonzero().squeeze(1)
        extras = {
            "time_outs": time_outs,
            "log": {
                "/curriculum/delta_p": delta_p,
                "/step/reward_rate": rate.index_select(0, flying_ids).mean()
                if flying_ids.numel() > 0
                else torch.tensor(0.0),
                "/step/failures": failed.float().mean(),
            },
            "episode": {
                "avg_reward": episode_avg.index_select(0, done_ids),
                "failed": failed.index_select(0, done_ids).float(),
            }
            if done_ids.numel() > 0
            else {},
        }
        self.total_env_steps += self.num_envs
        if done_ids.numel() > 0:
            self._reset_envs(done_ids)
        self._obs = self._observe()
        return self.get_observations(), rewards.to(torch.float32), dones, extras

    # --- internals ------------------------------------------------------------------------------
    def _observe(self) -> torch.Tensor:
        """The policy input at the current time: window, observed point and observation
        vector in one launch (quad_rl.observation.observation_at)."""
        t = self.episode_length_buf.to(self.dtype) * self.control_dt
        return observation_at(
            self.sim, self.traj, t, self.layout, self.ee_offset_b, self.control_dt
        ).to(torch.float32)

    def _reset_envs(self, ids: torch.Tensor, first: bool = False) -> None:
        """Start new training episodes in environments `ids` (1-D long tensor)."""
        k = ids.numel()
        indices = range(self.episodes_started, self.episodes_started + k)
        self.episodes_started += k
        eps = make_episodes(
            self.cfg.task, self.seed, indices, purpose="train", device=self.device, dtype=self.dtype
        )
        plant = eps.plant(self.vehicle, self.cfg.dr_level)
        state = eps.initial_state(plant, track_ee=self.vehicle.is_manipulator)
        if first:
            self.plant, self.sim, self.traj = plant, state, eps.trajectory
            self._rate_sum = torch.zeros(self.num_envs, dtype=self.dtype, device=self.device)
            if self.cfg.stagger_first_episode:
                lengths = torch.randint(
                    1, self.cfg.episode_steps + 1, (self.num_envs,), generator=self._stagger
                )
                self.time_limit = lengths.to(self.device)
        else:
            self.plant = _scatter_plant(self.plant, ids, plant)
            self.sim = State(
                **{
                    f.name: getattr(self.sim, f.name).index_copy(0, ids, getattr(state, f.name))
                    for f in dataclasses.fields(State)
                }
            )
            self.traj = Trajectory(
                *(
                    getattr(self.traj, n).index_copy(0, ids, getattr(eps.trajectory, n))
                    for n in _TRAJECTORY_FIELDS
                )
            )
            self.time_limit = self.time_limit.index_fill(0, ids, self.cfg.episode_steps)
            self._rate_sum = self._rate_sum.index_fill(0, ids, 0.0)
        self.episode_length_buf = self.episode_length_buf.index_fill(0, ids, 0)

    def state_dict(self) -> dict:
        """Everything a resume needs to continue exactly: the counters and the in-flight
        episodes (vehicle states, per-environment plants, references, step counters, running
        scores and the current observation), as tensors on the CPU."""
        flight = {
            "sim": {f.name: getattr(self.sim, f.name) for f in dataclasses.fields(State)},
            "plant": {n: getattr(self.plant, n) for n in _PLANT_PER_ENV},
            "traj": {n: getattr(self.traj, n) for n in _TRAJECTORY_FIELDS},
            "episode_length_buf": self.episode_length_buf,
            "time_limit": self.time_limit,
            "rate_sum": self._rate_sum,
            "obs": self._obs,
        }
        return {
            "total_env_steps": self.total_env_steps,
            "episodes_started": self.episodes_started,
            "in_flight": _map_tensors(flight, lambda t: t.detach().cpu().clone()),
        }

    def load_state_dict(self, data: dict) -> None:
        """Restore STATE_DICT's counters and, when it holds them (checkpoints written since the
        exact resume), the in-flight episodes; older checkpoints restart the in-flight
        episodes from the next episode indices."""
        self.total_env_steps = int(data["total_env_steps"])
        self.episodes_started = int(data["episodes_started"])
        flight = data.get("in_flight")
        if flight is None:
            return
        if flight["episode_length_buf"].shape[0] != self.num_envs:
            raise ValueError(
                f"the checkpoint's environments number "
                f"{flight['episode_length_buf'].shape[0]}, this run has "
                f"{self.num_envs}"
            )
        flight = _map_tensors(flight, lambda t: t.to(self.device))
        self.sim = dataclasses.replace(self.sim, **flight["sim"])
        self.plant = dataclasses.replace(self.plant, **flight["plant"])
        self.traj = Trajectory(*(flight["traj"][n] for n in _TRAJECTORY_FIELDS))
        self.episode_length_buf = flight["episode_length_buf"]
        self.time_limit = flight["time_limit"]
        self._rate_sum = flight["rate_sum"]
        self._obs = flight["obs"]


def _map_tensors(tree, fn):
    """TREE (nested dicts of tensors) with FN applied to every tensor."""
    if isinstance(tree, dict):
        return {k: _map_tensors(v, fn) for k, v in tree.items()}
    return fn(tree)


_TRAJECTORY_FIELDS = ("amplitude", "frequency", "phase", "offset")
_PLANT_PER_ENV = ("mass", "inertia", "max_thrust", "thrust_coefficient")


def _scatter_plant(plant: Plant, ids: torch.Tensor, fresh: Plant) -> Plant:
    return dataclasses.replace(
        plant,
        **{n: getattr(plant, n).index_copy(0, ids, getattr(fresh, n)) for n in _PLANT_PER_ENV},
    )


__all__ = ["QuadTrackingEnv", "HORIZON"]
