"""Ball catching (SPEC.md, experiment 4): ballistic throws, the goal they give, the catch rule.

World frame ENU, SI units. One *evaluation* lasts `throws` x `period` s (5 x 2 s = 10 s = 500
control steps). Throw j leaves at t_j = j * period from height `throw_height` (2 m) with a
horizontal velocity drawn U[-1, 1] m/s per axis and the vertical speed that makes it cross the
catch height (0.5 m) on its way down exactly T s later (the time-to-catch):

    z(tau) = z0 + v_z tau - g tau^2 / 2 = z_c at tau = T  =>  v_z = (z_c - z0 + g T^2 / 2) / T

(v_z = 6.5 m/s gives T = 1.526 s, SPEC.md's 1.53 s). No drag, no spin.

Choices this module makes (SPEC.md leaves them open):
- the vehicle's tracked point (the end-effector) starts at rest at `start` (0, 0, 0.5) m, level,
  heading 0. Where the throws leave from (`throw_origin`):
  * 'start' (default, as the authors' code): every throw leaves from directly above the start
    position, so throw j asks the vehicle to fly from the crossing point of throw j - 1 to
    start + v_h,j T;
  * 'previous' (the project's former geometry, task 'ball-<T>-chained'): throw j > 0 leaves
    from directly above the crossing point of throw j - 1 (where a vehicle that caught the last
    ball is), so every throw asks for a displacement of v_h,j T;
- at the throw the controller's goal becomes the crossing point (x_c, y_c, z_c) with heading 0:
  a constant reference (a hover goal, A = 0) until the next throw; the horizon a controller sees
  repeats the current goal (nobody knows the next throw before it leaves);
- a catch: the end-effector within `catch_radius` (0.04 m) horizontally of the ball at its
  crossing time, the end-effector position linearly interpolated between the two samples around
  that time (control steps are 0.02 s; T is a multiple of 0.01 s). A diverged vehicle misses.

The throws' random numbers are a counter-based hash of (purpose, seed, evaluation index)
(quad_sim.episodes.counter_uniforms): an evaluation is bit-identical alone or in a batch, in the
batched rollout, the ball node and the analysis of a bag. The same evaluation index gives the
same horizontal velocities for every time-to-catch, so the time-to-catch comparison is paired.
"""

import math
from dataclasses import dataclass

import numpy as np
import torch

from quad_sim.episodes import BALL_STREAM, EpisodeBatch, counter_uniforms, make_episodes
from quad_sim.tasks import ReferenceWindow

GRAVITY = 9.81
"""m/s^2 (as quad_sim.dynamics)."""
TIMES_TO_CATCH = (0.79, 1.09, 1.53, 1.99)
"""SPEC.md's times-to-catch, s."""
TASK_PREFIX = "ball-"
"""Ball catching is the task 'ball-<T>' (e.g. 'ball-1.53'), or 'ball-<T>-chained' for the
'previous' throw origin: everything that regenerates an episode from (task, seed, index,
purpose) (sim node, ball node, bag analysis) then gets the throws of that time-to-catch and
geometry."""
THROW_ORIGINS = ("start", "previous")
CHAINED_SUFFIX = "-chained"


@dataclass(frozen=True)
class BallConfig:
    time_to_catch: float = 1.53
    """T: time from the throw to the crossing of the catch height, s."""
    throws: int = 5
    """Throws per evaluation."""
    period: float = 2.0
    """Time between throws, s."""
    throw_height: float = 2.0
    """Launch height, m."""
    catch_height: float = 0.5
    """Height at which the ball is caught, m."""
    max_horizontal_speed: float = 1.0
    """Horizontal launch velocity ~ U[-v, v] per axis, m/s."""
    catch_radius: float = 0.04
    """Horizontal distance within which the end-effector catches the ball, m."""
    start: tuple = (0.0, 0.0, 0.5)
    """Initial end-effector position (world), m; the vehicle starts at rest, level, heading 0."""
    throw_origin: str = "start"
    """Where throw j > 0 leaves from: above the start ('start', the authors' geometry) or above
    the crossing point of throw j - 1 ('previous')."""

    def __post_init__(self):
        def bad(name, why):
            raise ValueError(f"ball config: '{name}' {why}, got {getattr(self, name)!r}")

        if not (0 < self.time_to_catch < self.period):
            bad("time_to_catch", f"must be in (0, period = {self.period}) s")
        if not (isinstance(self.throws, int) and self.throws >= 1):
            bad("throws", "must be an integer >= 1")
        if not self.throw_height > self.catch_height:
            bad("throw_height", f"must be above the catch height {self.catch_height} m")
        if not (self.max_horizontal_speed >= 0 and math.isfinite(self.max_horizontal_speed)):
            bad("max_horizontal_speed", "must be a finite number >= 0")
        if not self.catch_radius > 0:
            bad("catch_radius", "must be positive")
        if len(self.start) != 3:
            bad("start", "must be (x, y, z)")
        if self.throw_origin not in THROW_ORIGINS:
            bad("throw_origin", f"must be one of {THROW_ORIGINS}")

    @property
    def duration(self) -> float:
        """Length of one evaluation, s."""
        return self.throws * self.period


def vertical_speed(time_to_catch: float, config: BallConfig = BallConfig()) -> float:
    """Launch vertical speed (m/s) for which the ball crosses the catch height T s later."""
    drop = config.catch_height - config.throw_height
    return (drop + 0.5 * GRAVITY * time_to_catch**2) / time_to_catch


def crossing_time(v_z: float, config: BallConfig = BallConfig()) -> float:
    """Time (s) after the throw at which a ball launched at v_z (m/s) crosses the catch height
    on its way down: the larger root of z0 + v_z t - g t^2 / 2 = z_c."""
    drop = config.throw_height - config.catch_height
    return (v_z + math.sqrt(v_z**2 + 2 * GRAVITY * drop)) / GRAVITY


@dataclass(frozen=True)
class Throws:
    """The throws of N evaluations (float64, CPU: the exact numbers every consumer shares)."""

    config: BallConfig
    launch_w: np.ndarray
    """(N, J, 3) launch positions, m."""
    velocity_w: np.ndarray
    """(N, J, 3) launch velocities, m/s."""
    throw_time: np.ndarray
    """(J,) throw times from the start of the evaluation, s."""
    crossing_w: np.ndarray
    """(N, J, 3) crossing points (the ball at the catch height), m."""

    @property
    def crossing_time(self) -> np.ndarray:
        """(J,) absolute crossing times, s."""
        return self.throw_time + self.config.time_to_catch

    def ball_at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position (N, 3) m, velocity (N, 3) m/s of the ball in flight at time t (s), and the
        index of its throw (the latest throw at or before t; throw 0 before t = 0)."""
        j = int(np.clip(np.floor(t / self.config.period + 1e-9), 0, len(self.throw_time) - 1))
        tau = t - self.throw_time[j]
        g = np.array([0.0, 0.0, -GRAVITY])
        pos = self.launch_w[:, j] + self.velocity_w[:, j] * tau + 0.5 * g * tau**2
        return pos, self.velocity_w[:, j] + g * tau, j


def make_throws(config: BallConfig, seed: int, indices, purpose: str = "eval") -> Throws:
    """The throws of evaluations `indices` (see the module docstring)."""
    idx = np.atleast_1d(np.asarray(indices, dtype=np.int64))
    n, j = idx.shape[0], config.throws
    u = counter_uniforms(BALL_STREAM, seed, idx, 2 * j, purpose).reshape(n, j, 2)
    v_h = config.max_horizontal_speed * (2.0 * u - 1.0)
    v_z = vertical_speed(config.time_to_catch, config)
    velocity = np.concatenate((v_h, np.full((n, j, 1), v_z)), 2)
    launch = np.zeros((n, j, 3))
    crossing = np.zeros((n, j, 3))
    start = np.broadcast_to(np.asarray(config.start, dtype=np.float64)[:2], (n, 2))
    here = start
    for k in range(j):
        launch[:, k, :2] = here if config.throw_origin == "previous" else start
        launch[:, k, 2] = config.throw_height
        crossing[:, k, :2] = launch[:, k, :2] + v_h[:, k] * config.time_to_catch
        crossing[:, k, 2] = config.catch_height
        here = crossing[:, k, :2]
    throw_time = np.arange(j) * config.period
    return Throws(config, launch, velocity, throw_time, crossing)


@dataclass(frozen=True)
class GoalSequence:
    """Piecewise-constant goals (a hover goal per throw), duck-typing quad_sim.tasks.Trajectory
    (window, derivatives, at, index) so the batched rollout and EpisodeBatch run it unchanged.

    The goal of throw j, g_j = (crossing point, heading 0), holds from its throw time on."""

    goals: torch.Tensor
    """(N, J, 4) goal per throw: x, y, z (m, world) and yaw (rad)."""
    switch_times: torch.Tensor
    """(J,) throw times, s (the first is 0)."""

    @staticmethod
    def from_throws(throws: Throws, device=None, dtype=torch.float32) -> "GoalSequence":
        n, j = throws.crossing_w.shape[:2]
        goals = np.concatenate((throws.crossing_w, np.zeros((n, j, 1))), 2)
        return GoalSequence(
            torch.as_tensor(goals).to(device=device, dtype=dtype),
            torch.as_tensor(throws.throw_time).to(device=device, dtype=dtype),
        )

    def times(self, t) -> torch.Tensor:
        t = torch.as_tensor(t, dtype=self.goals.dtype, device=self.goals.device)
        return t.expand(self.goals.shape[0]) if t.dim() == 0 else t

    def at(self, t) -> torch.Tensor:
        """(N, 4) the goal in force at time t (s)."""
        t = self.times(t)
        j = (torch.searchsorted(self.switch_times, t.contiguous(), right=True) - 1).clamp(min=0)
        return self.goals[torch.arange(self.goals.shape[0], device=t.device), j]

    def derivatives(self, t, order: int = 0) -> torch.Tensor:
        """(N, order + 1, 4): the goal, then zeros (a constant reference)."""
        g = self.at(t)
        return torch.cat((g[:, None], g.new_zeros(g.shape[0], order, 4)), 1)

    def window(self, t, horizon: int, dt: float) -> ReferenceWindow:
        """The current goal repeated over the horizon, rate 0 (the next throw is not known)."""
        g = self.at(t)
        return ReferenceWindow(
            g[:, None].expand(-1, horizon + 1, -1).contiguous(), torch.zeros_like(g)
        )

    def index(self, idx) -> "GoalSequence":
        return GoalSequence(self.goals[idx], self.switch_times)

    @staticmethod
    def cat(parts) -> "GoalSequence":
        """The sequences of several batches (same throw times) as one batch."""
        return GoalSequence(torch.cat([p.goals for p in parts]), parts[0].switch_times)


def task_name(time_to_catch: float, throw_origin: str = "start") -> str:
    """The task name of ball catching at time-to-catch T (s): 'ball-1.53', or
    'ball-1.53-chained' for throws from the previous crossing point."""
    if throw_origin not in THROW_ORIGINS:
        raise ValueError(f"throw_origin must be one of {THROW_ORIGINS}, got {throw_origin!r}")
    suffix = CHAINED_SUFFIX if throw_origin == "previous" else ""
    return f"{TASK_PREFIX}{time_to_catch:g}{suffix}"


def parse_task(task: str) -> BallConfig | None:
    """The BallConfig of a task 'ball-<T>[-chained]', None for any other task; a malformed or
    out-of-range T is a ValueError naming the task."""
    if not task.startswith(TASK_PREFIX):
        return None
    text, origin = task[len(TASK_PREFIX) :], "start"
    if text.endswith(CHAINED_SUFFIX):
        text, origin = text[: -len(CHAINED_SUFFIX)], "previous"
    try:
        t = float(text)
    except ValueError:
        raise ValueError(
            f"ball task '{task}': expected 'ball-<time-to-catch s>[-chained]', e.g. "
            f"'{task_name(1.53)}'"
        ) from None
    try:
        return BallConfig(time_to_catch=t, throw_origin=origin)
    except ValueError as exc:
        raise ValueError(f"ball task '{task}': {exc}") from None


def ball_episodes(
    throws: Throws, seed: int, indices, purpose: str = "eval", device=None, dtype=torch.float32
) -> EpisodeBatch:
    """Episodes that fly the throws' goal sequence from rest at the configured start (level,
    heading 0, no domain randomisation); the tracked point starts at `start`."""
    idx = torch.as_tensor(np.atleast_1d(np.asarray(indices, dtype=np.int64)), device=device)
    n = idx.shape[0]
    goals = GoalSequence.from_throws(throws, device=device, dtype=dtype)
    start = torch.as_tensor(np.asarray(throws.config.start, dtype=np.float64)).to(device, dtype)
    zeros3 = torch.zeros(n, 3, device=device, dtype=dtype)
    return EpisodeBatch(
        task=task_name(throws.config.time_to_catch, throws.config.throw_origin),
        seed=int(seed),
        purpose=purpose,
        indices=idx,
        trajectory=goals,
        position_offset=start - goals.at(0.0)[:, :3],
        velocity_offset=zeros3,
        yaw=torch.zeros(n, device=device, dtype=dtype),
        omega_b=zeros3.clone(),
        dr_unit=torch.zeros(n, 5, device=device, dtype=dtype),
    )


def task_episodes(
    task: str, seed: int, indices, purpose: str = "eval", device=None, dtype=torch.float32
) -> EpisodeBatch:
    """Episodes of any task: quad_sim.episodes.make_episodes, or ball catching ('ball-<T>')."""
    config = parse_task(task)
    if config is None:
        return make_episodes(task, seed, indices, purpose, device=device, dtype=dtype)
    return ball_episodes(
        make_throws(config, seed, indices, purpose), seed, indices, purpose, device, dtype
    )


def miss_distances(times: np.ndarray, ee_xy: np.ndarray, throws: Throws) -> np.ndarray:
    """(N, J) horizontal distance (m) of the end-effector from ball j at its crossing time.
    times (S,) increasing sample times (s); ee_xy (N, S, 2) end-effector x, y (m) at those
    times, linearly interpolated (NaN after a failure). NaN when the crossing is outside the
    samples."""
    times = np.asarray(times, dtype=np.float64)
    ee_xy = np.asarray(ee_xy, dtype=np.float64)
    n, j = throws.crossing_w.shape[:2]
    dist = np.full((n, j), np.nan)
    for k, tc in enumerate(throws.crossing_time):
        hi = int(np.searchsorted(times, tc - 1e-9))
        if hi >= len(times) or (hi == 0 and abs(times[0] - tc) > 1e-9):
            continue
        lo = max(hi - 1, 0)
        span = times[hi] - times[lo]
        w = 0.0 if span <= 0 else (tc - times[lo]) / span
        xy = (1 - w) * ee_xy[:, lo] + w * ee_xy[:, hi]
        dist[:, k] = np.linalg.norm(xy - throws.crossing_w[:, k, :2], axis=1)
    return dist


def catch_test(times: np.ndarray, ee_xy: np.ndarray, throws: Throws) -> np.ndarray:
    """(N, J) bool: the end-effector within the catch radius (horizontally) of ball j at its
    crossing time (miss_distances); a NaN (failure, crossing not sampled) is a miss."""
    dist = miss_distances(times, ee_xy, throws)
    with np.errstate(invalid="ignore"):
        return np.isfinite(dist) & (dist <= throws.config.catch_radius)
