"""Evaluate controller X under condition Y: one type (Condition) and one function (evaluate).

    from quad_eval.evaluation import Condition, evaluate
    cond = Condition("quadrotor", "lissajous", purpose="eval", episodes=1000, seed=0)
    result = evaluate(build_controller("gc", "GC-Opt-Liss-FF", cond.vehicle_params), cond)
    result.summary()      # summarize(metrics) plus the condition's record()

A Condition names the episodes (task, purpose stream of SPEC.md, seed, indices 0..episodes-1),
the plant (vehicle, dynamics, DR level), the tracked point and the objective, and the numeric
precision of the run. Every tuning, validation, evaluation and report builds its episodes and
its rollout here (quad_eval.rollout.rollout does the closed loop)."""

import dataclasses
import math
from dataclasses import dataclass, field

import torch

from quad_eval.metrics import EpisodeMetrics, summarize
from quad_eval.objective import ObjectiveConfig
from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.ball import TIMES_TO_CATCH, BallConfig, GoalSequence, task_episodes, task_name
from quad_sim.dynamics import MODELS, DynamicsConfig
from quad_sim.episodes import EpisodeBatch
from quad_sim.state import State
from quad_sim.tasks import CONTROL_DT, EPISODE_STEPS, TASKS
from quad_sim.vehicles import TRACKED_POINTS, VehicleParams, load_vehicle

PURPOSES = ("tune", "val", "eval")
"""The episode streams an evaluation may use (SPEC.md): 'tune' optimises GC gains, 'val'
chooses (a checkpoint, a recipe, a trial), 'eval' is only ever reported."""
DTYPES = ("float32", "float64")
BALL = "ball"
"""Task of a ball-catching evaluation: every time-to-catch in one batch (quad_sim.ball)."""


def _bad(name: str, message: str):
    raise ValueError(f"Condition.{name} {message}")


@dataclass(frozen=True)
class Condition:
    """What an evaluation runs on. Frozen and hashable (a cache key)."""

    vehicle: str | VehicleParams = "quadrotor"
    """Built-in vehicle name, vehicle YAML file, or VehicleParams (e.g. another motor lag)."""
    task: str = "lissajous"
    """'lissajous', 'hover', 'ball-<T>[-chained]', or 'ball' (every times_to_catch at once)."""
    dynamics: str = "simple"
    """'simple' or 'realistic' (quad_sim.dynamics)."""
    dr_level: float = 0.0
    """Domain randomisation level p in [0, 1): mass, inertia, T/W scaled by U[1-p, 1+p]."""
    purpose: str = "eval"
    """Episode stream: 'tune', 'val' or 'eval' (PURPOSES)."""
    seed: int = 0
    """Episode seed."""
    episodes: int = 1000
    """Episodes 0..episodes-1 (task 'ball': evaluations per time-to-catch)."""
    steps: int | None = None
    """Control steps per episode; None: the task's length (EPISODE_STEPS; ball: its throws)."""
    point: str | None = None
    """Tracked point 'ee' or 'com'; None: the vehicle's default_point."""
    objective: ObjectiveConfig = field(default_factory=ObjectiveConfig)
    also_delta_p: tuple = ()
    """Also score every episode at these position tolerances (EpisodeMetrics.reward_at)."""
    keep_terms: bool = False
    """Also keep each term of the reward per episode (EpisodeMetrics.reward_terms)."""
    times_to_catch: tuple = TIMES_TO_CATCH
    """Task 'ball' only: the times-to-catch (s), batched T-major."""
    throw_origin: str = "start"
    """Task 'ball' only: quad_sim.ball.BallConfig.throw_origin ('start' | 'previous')."""
    dtype: str = "float32"
    """Precision of the episodes and the plant ('float32' | 'float64'); the controller must
    use the same."""
    device: str = "cpu"

    def __post_init__(self):
        if not isinstance(self.vehicle, (str, VehicleParams)):
            _bad(
                "vehicle",
                f"must be a vehicle name, YAML file or VehicleParams, got {self.vehicle!r}",
            )
        if not isinstance(self.task, str) or not (
            self.task in TASKS or self.task == BALL or self.task.startswith("ball-")
        ):
            _bad("task", f"must be one of {sorted(TASKS)}, 'ball' or 'ball-<T>', got {self.task!r}")
        if self.dynamics not in MODELS:
            _bad("dynamics", f"must be one of {MODELS}, got {self.dynamics!r}")
        if not (isinstance(self.dr_level, (int, float)) and 0.0 <= self.dr_level < 1.0):
            _bad("dr_level", f"must be in [0, 1), got {self.dr_level!r}")
        if self.purpose not in PURPOSES:
            _bad("purpose", f"must be one of {PURPOSES}, got {self.purpose!r}")
        for name in ("seed", "episodes", "steps"):
            value, low = getattr(self, name), 0 if name == "seed" else 1
            if value is None and name == "steps":
                continue
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                _bad(name, f"must be an integer >= {low}, got {value!r}")
        if self.point is not None and self.point not in TRACKED_POINTS:
            _bad("point", f"must be one of {TRACKED_POINTS} or None, got {self.point!r}")
        if not isinstance(self.objective, ObjectiveConfig):
            _bad("objective", f"must be an ObjectiveConfig, got {self.objective!r}")
        for d in self.also_delta_p:
            if not (isinstance(d, (int, float)) and d > 0 and math.isfinite(d)):
                _bad("also_delta_p", f"must hold positive tolerances, got {self.also_delta_p!r}")
        if self.dtype not in DTYPES:
            _bad("dtype", f"must be one of {DTYPES}, got {self.dtype!r}")
        if self.task == BALL:
            for t in self.times_to_catch:
                BallConfig(time_to_catch=float(t), throw_origin=self.throw_origin)  # validates

    @property
    def vehicle_params(self) -> VehicleParams:
        v = self.vehicle
        return v if isinstance(v, VehicleParams) else load_vehicle(v)

    @property
    def tracked_point(self) -> str:
        """'ee' or 'com': `point`, or the vehicle's default."""
        return self.vehicle_params.tracked_point(self.point)

    @property
    def torch_dtype(self) -> torch.dtype:
        return getattr(torch, self.dtype)

    @property
    def control_steps(self) -> int:
        """`steps`, or the task's own length."""
        if self.steps is not None:
            return self.steps
        if self.task == BALL:
            return round(BallConfig(throw_origin=self.throw_origin).duration / CONTROL_DT)
        return EPISODE_STEPS

    def make_episodes(self, repeats: int = 1) -> EpisodeBatch:
        """The episodes: 0..episodes-1 of (task, seed, purpose), the whole batch `repeats`
        times (row r * episodes + j is episode j; several parameter sets in one rollout).
        Task 'ball': the evaluations of every time-to-catch, T-major."""
        if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
            raise ValueError(f"repeats must be an integer >= 1, got {repeats!r}")
        kw = dict(purpose=self.purpose, device=self.device, dtype=self.torch_dtype)
        if self.task == BALL:
            batches = [
                task_episodes(
                    task_name(t, self.throw_origin), self.seed, range(self.episodes), **kw
                )
                for t in self.times_to_catch
            ]
            episodes = _concat(batches)
        else:
            episodes = task_episodes(self.task, self.seed, range(self.episodes), **kw)
        if repeats == 1:
            return episodes
        return episodes.index(
            torch.arange(episodes.num, device=episodes.indices.device).repeat(repeats)
        )

    def rollout_config(self, keep_history: bool = False) -> RolloutConfig:
        return RolloutConfig(
            vehicle=self.vehicle_params,
            dynamics=DynamicsConfig(model=self.dynamics),
            dr_level=float(self.dr_level),
            objective=self.objective,
            steps=self.control_steps,
            track=self.tracked_point,
            keep_history=keep_history,
            also_delta_p=tuple(self.also_delta_p),
            keep_terms=self.keep_terms,
        )

    def record(self) -> dict:
        """The condition as plain JSON values (what a metadata file or a table row records)."""
        vehicle = self.vehicle_params
        out = {
            "vehicle": vehicle.name,
            "task": self.task,
            "dynamics": self.dynamics,
            "dr_level": float(self.dr_level),
            "purpose": self.purpose,
            "seed": self.seed,
            "episodes": self.episodes,
            "steps": self.control_steps,
            "point": self.tracked_point,
            "delta_p": self.objective.delta_p,
            "kernel": self.objective.kernel,
            "dtype": self.dtype,
        }
        if isinstance(self.vehicle, VehicleParams):
            out["motor_time_constant"] = vehicle.motor_time_constant
        if self.task == BALL:
            out |= {
                "times_to_catch": [float(t) for t in self.times_to_catch],
                "throw_origin": self.throw_origin,
            }
        return out

    def replace(self, **changes) -> "Condition":
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class Evaluation:
    """The outcome of evaluate(): per-episode metrics (with error histories when asked for)."""

    condition: Condition
    episodes: EpisodeBatch
    metrics: EpisodeMetrics
    final_state: State

    def summary(self) -> dict:
        """summarize(metrics) (mean/std/median/IQR, failures) and the condition's record()."""
        return summarize(self.metrics) | self.condition.record()


def evaluate(
    controller,
    condition: Condition,
    *,
    keep_history: bool = False,
    observer=None,
    progress=None,
    repeats: int = 1,
) -> Evaluation:
    """Run `controller` on the episodes of `condition` in one batched closed-loop rollout
    (no autograd). keep_history: keep the per-step errors (EpisodeMetrics.error_history).
    observer(k, t, point) and progress(step, steps): as quad_eval.rollout.rollout. repeats:
    Condition.make_episodes (a controller holding repeats x episodes parameter rows)."""
    if not isinstance(condition, Condition):
        raise TypeError(
            f"condition must be a quad_eval.evaluation.Condition, got {type(condition).__name__}"
        )
    dtype = getattr(controller, "dtype", None)
    if dtype is not None and dtype != condition.torch_dtype:
        raise ValueError(
            f"the controller computes in {dtype} but Condition.dtype is "
            f"'{condition.dtype}': build both with the same dtype"
        )
    episodes = condition.make_episodes(repeats)
    with torch.inference_mode():
        result = rollout(
            controller,
            episodes,
            condition.rollout_config(keep_history),
            progress=progress,
            observer=observer,
        )
    return Evaluation(condition, episodes, result.metrics, result.final_state)


def _concat(batches: list[EpisodeBatch]) -> EpisodeBatch:
    """Ball-catching batches of several times-to-catch as one (task 'ball')."""
    cat = {
        f: torch.cat([getattr(b, f) for b in batches])
        for f in ("indices", "position_offset", "velocity_offset", "yaw", "omega_b", "dr_unit")
    }
    return EpisodeBatch(
        task=BALL,
        seed=batches[0].seed,
        purpose=batches[0].purpose,
        trajectory=GoalSequence.cat([b.trajectory for b in batches]),
        **cat,
    )
