"""The simulator's episodes and lockstep handshake as pure code (sim_node only wires it to ROS).

One SimSession owns the running episode: its plant and state, the held command, the physics
step counter, and the clock bookkeeping of both modes:

* lockstep: after the state at control step k (stamp t_k) the session awaits the command stamped
  t_k; that command runs the control step's physics ticks at once. A command for another stamp
  is stale (counted, ignored, the first one reported), except an exact repeat of the command
  just applied: the controller's answer to a state the simulator re-offered. `watchdog`
  re-offers the state once at half the timeout (a controller that matched late missed it) and
  aborts the episode at the timeout.
* realtime: `realtime_tick` runs one physics step with the held command; a command stamped
  before the episode is stale; a control step with no command by the next one is dropped.

Every method returns the outputs the node must publish, in order: PublishState (odom, ee_odom,
/clock), EpisodeStart / EpisodeEnd (JSON on `episode`) and Event (JSON on `events`).
Stamps are sim time in integer ns: episode start + k * physics_dt, monotonic across episodes.
"""

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import torch

from quad_sim.ball import task_episodes
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.lockstep import dt_ns, episode_event
from quad_sim.state import State
from quad_sim.stats import percentiles
from quad_sim.vehicles import GRAVITY, load_vehicle, vehicle_to_dict

FIRST_EPISODE_START_NS = 1_000_000_000
"""Sim time of the first episode (1 s: a zero /clock means 'time not set' in ROS)."""

EPISODE_FIELDS = (
    "vehicle",
    "dynamics",
    "dr_level",
    "task",
    "seed",
    "episode_index",
    "purpose",
    "track",
    "steps",
    "label",
)
"""What names an episode (the sim_node parameters of the same names)."""


@dataclass(frozen=True)
class PublishState:
    """Publish `state` (batch 1) stamped `stamp_ns`; `control_step` when it is on the grid."""

    stamp_ns: int
    state: State
    control_step: bool


@dataclass(frozen=True)
class EpisodeStart:
    text: str
    """JSON of the start event."""


@dataclass(frozen=True)
class EpisodeEnd:
    event: dict


@dataclass(frozen=True)
class Event:
    kind: str
    detail: str
    stamp_ns: int | None = None


class SimSession:
    """Episodes of one simulated vehicle (batch 1).

    wall_ns / monotonic_s are the clocks (injectable for tests): wall_ns times realtime periods
    and latencies, monotonic_s the lockstep watchdog."""

    def __init__(
        self,
        clock_mode: str,
        physics_dt: float,
        control_dt: float,
        dtype=torch.float64,
        command_topic: str = "cmd_wrench",
        run_id: str = "",
        wall_ns: Callable[[], int] = time.perf_counter_ns,
        monotonic_s: Callable[[], float] = time.monotonic,
    ):
        n = control_dt / physics_dt
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            raise ValueError(
                f"control_dt {control_dt} must be a whole multiple of physics_dt {physics_dt}"
            )
        self.clock_mode, self.dtype, self.run_id = clock_mode, dtype, run_id
        self.physics_dt, self.control_dt = physics_dt, control_dt
        self.physics_dt_ns, self.control_dt_ns = dt_ns(physics_dt), dt_ns(control_dt)
        self.substeps = int(round(n))
        self.command_topic = command_topic
        self.wall_ns, self.monotonic_s = wall_ns, monotonic_s
        self.episode: dict | None = None
        """The start event of the running episode (None between episodes)."""
        self.episode_id = -1
        self.next_start_ns = FIRST_EPISODE_START_NS
        self.awaiting_ns: int | None = None
        """lockstep: the stamp of the command the session waits for."""
        self.applied: tuple[int, tuple] | None = None
        """lockstep: (stamp, wrench) of the command applied last in this episode."""

    # ------------------------------------------------------------------ episodes
    @property
    def stamp_ns(self) -> int:
        """Stamp of the current state."""
        return self.start_ns + self.k_phys * self.physics_dt_ns

    def start(self, params: dict, now_ns: Callable[[], int] = lambda: 0) -> tuple[bool, str, list]:
        """Start the episode `params` (EPISODE_FIELDS) name, aborting a running one.

        now_ns: the node clock, read once the episode is built (realtime: an episode never
        starts in the past). Returns (ok, start-event JSON or the reason it cannot start,
        outputs)."""
        out = []
        if self.episode is not None:
            out += self.end("aborted", "reset during the episode")
        try:
            vehicle = load_vehicle(params["vehicle"])
            episodes = task_episodes(
                params["task"],
                params["seed"],
                [params["episode_index"]],
                params["purpose"],
                dtype=self.dtype,
            )
            plant = episodes.plant(vehicle, params["dr_level"])
            track = vehicle.tracked_point(None if params["track"] == "auto" else params["track"])
            state = episodes.initial_state(plant, track_ee=track == "ee")
        except (ValueError, FileNotFoundError) as exc:
            return False, f"cannot start episode: {exc}", out
        self.vehicle, self.plant, self.state = vehicle, plant, state
        self.dynamics = DynamicsConfig(model=params["dynamics"], dt=self.physics_dt)
        hover = float(plant.mass[0]) * GRAVITY
        self.command = torch.tensor([[hover, 0.0, 0.0, 0.0]], dtype=self.dtype)
        self.k_phys = 0
        self.episode_id += 1
        self.start_ns = self.next_start_ns
        if self.clock_mode == "realtime":
            self.start_ns = max(self.start_ns, now_ns())
        self.faults = {"non_finite": 0, "out_of_range": 0, "stale": 0}
        self.applied = None
        self.periods_ns, self.latencies_ns, self.dropped = [], [], 0
        self.answered: set[int] = set()
        self.publish_wall: dict[int, int] = {}
        self.wall_start_ns = self.wall_ns()
        self.last_tick_ns = self.wall_start_ns
        self.episode = dict(
            event="start",
            episode_id=self.episode_id,
            task=params["task"],
            seed=params["seed"],
            index=params["episode_index"],
            purpose=params["purpose"],
            vehicle=vehicle.name,
            vehicle_params=vehicle_to_dict(vehicle),
            dynamics=params["dynamics"],
            dr_level=params["dr_level"],
            track=track,
            steps=params["steps"],
            start_ns=self.start_ns,
            control_dt=self.control_dt,
            physics_dt=self.physics_dt,
            clock_mode=self.clock_mode,
            dtype=str(self.dtype).replace("torch.", ""),
            label=params["label"],
            run_id=self.run_id,
        )
        text = episode_event(**self.episode)
        out += [EpisodeStart(text), self._publish()]
        out += self._close_control_step()
        return True, text, out

    def end(self, status: str, error: str | None = None, failed_step: int = -1) -> list:
        """End the running episode: status completed | failed | aborted."""
        if self.episode is None:
            return []
        wall = (self.wall_ns() - self.wall_start_ns) * 1e-9
        k_ctrl = self.k_phys // self.substeps
        timing = {"wall_s": wall, "control_steps_per_s": k_ctrl / wall if wall > 0 else None}
        if self.clock_mode == "realtime":
            ms = [p * 1e-6 for p in self.periods_ns]
            timing |= {
                "period_ms": percentiles(ms),
                "jitter_ms": percentiles([abs(p - self.physics_dt * 1e3) for p in ms]),
                "latency_ms": percentiles([x * 1e-6 for x in self.latencies_ns]),
                "dropped_commands": self.dropped,
            }
        event = dict(
            event="end",
            episode_id=self.episode_id,
            status=status,
            error=error,
            steps_done=k_ctrl,
            failed_step=failed_step,
            end_ns=self.stamp_ns,
            faults=dict(self.faults),
            timing=timing,
            label=self.episode["label"],
            index=self.episode["index"],
            run_id=self.episode["run_id"],
        )
        self.episode = None
        self.awaiting_ns = None
        # The next episode starts one control period after the last stamp (monotonic clock).
        self.next_start_ns = event["end_ns"] + self.control_dt_ns
        return [EpisodeEnd(event)]

    # ------------------------------------------------------------------ stepping
    def _publish(self) -> PublishState:
        return PublishState(self.stamp_ns, self.state, self.k_phys % self.substeps == 0)

    def publishing(self, out: PublishState) -> None:
        """The node is about to publish `out` (realtime: the latency of the command that
        answers a control-step state is measured from this moment)."""
        if self.clock_mode == "realtime" and out.control_step:
            self.publish_wall[out.stamp_ns] = self.wall_ns()
            if len(self.publish_wall) > 8:
                self.publish_wall.pop(next(iter(self.publish_wall)))

    def physics_tick(self) -> list:
        """One physics step with the held command; close the control step when one is due."""
        self.state = step(self.plant, self.state, self.command, self.dynamics)
        self.k_phys += 1
        if bool(self.state.failed[0]):
            why = (
                "non-finite state after a non-finite command"
                if self.faults["non_finite"]
                else "non-finite state"
            )
            return [self._publish()] + self.end(
                "failed", why, failed_step=(self.k_phys - 1) // self.substeps
            )
        out = [self._publish()]
        if self.k_phys % self.substeps == 0:
            out += self._close_control_step()
        return out

    def _close_control_step(self) -> list:
        k = self.k_phys // self.substeps
        if k >= self.episode["steps"]:
            return self.end("completed")
        if self.clock_mode == "lockstep":
            self.awaiting_ns = self.stamp_ns
            self.wait_since = self.monotonic_s()
            self.resent = False
        elif k > 0:
            previous = self.stamp_ns - self.control_dt_ns
            if previous not in self.answered:
                self.dropped += 1
            self.answered.discard(previous)
        return []

    def timer_started(self) -> None:
        """realtime: the node (re)started its physics timer; periods count from now."""
        self.last_tick_ns = self.wall_ns()

    def realtime_tick(self) -> list:
        """realtime: the wall timer's physics step."""
        if self.episode is None:
            return []
        now = self.wall_ns()
        if self.k_phys > 0:
            self.periods_ns.append(now - self.last_tick_ns)
        self.last_tick_ns = now
        return self.physics_tick()

    def watchdog(self, timeout_s: float) -> list:
        """lockstep: re-offer the awaited state once at timeout/2; abort at the timeout."""
        if self.awaiting_ns is None or self.episode is None:
            return []
        waited = self.monotonic_s() - self.wait_since
        out = []
        if waited > timeout_s / 2 and not self.resent:
            # A controller that matched our publishers late missed the state: offer it once more
            # (duplicates are harmless: every node keys on the stamp).
            self.resent = True
            out.append(self._publish())
        if waited > timeout_s:
            k = (self.awaiting_ns - self.start_ns) // self.control_dt_ns
            what = f"no command on {self.command_topic} for control step {k}"
            out.append(
                Event("timeout", f"{what} (stamp {self.awaiting_ns} ns) within {timeout_s} s")
            )
            out += self.end("aborted", f"{what} within {timeout_s} s (controller silent or dead?)")
        return out

    # ------------------------------------------------------------------ commands
    def on_command(self, stamp_ns: int, wrench) -> list:
        """A command (thrust N, Mx, My, Mz N m; body frame) stamped stamp_ns."""
        if self.episode is None:
            return []
        if self.clock_mode == "lockstep" and stamp_ns != self.awaiting_ns:
            if self.applied == (stamp_ns, tuple(wrench)):
                return []  # the same answer again, to a state re-offered by the watchdog
            self.faults["stale"] += 1
            if self.faults["stale"] > 1:
                return []
            awaited = "nothing" if self.awaiting_ns is None else f"stamp {self.awaiting_ns} ns"
            return [
                Event(
                    "stale_command",
                    f"command on {self.command_topic} stamped {stamp_ns} ns while the "
                    f"simulator awaited {awaited}: ignored; counted per episode",
                    stamp_ns,
                )
            ]
        out = []
        if not all(math.isfinite(x) for x in wrench):
            # Reported, not replaced: the command acts as it does in the batched rollouts (the
            # state turns non-finite, the episode fails and is scored as a crash), so a NaN
            # controller scores the same through the nodes and offline.
            self.faults["non_finite"] += 1
            if self.faults["non_finite"] <= 5:  # the end event carries the full count
                out.append(
                    Event(
                        "non_finite_command",
                        f"non-finite command {list(wrench)} on "
                        f"{self.command_topic} at stamp {stamp_ns}: applied as in the "
                        "batched rollouts (the episode fails)",
                        stamp_ns,
                    )
                )
            return out + self._apply(stamp_ns, wrench)
        limits = self.plant.moment_limits.tolist()
        thrust_max = float(self.plant.max_thrust[0])
        if not (
            0.0 <= wrench[0] <= thrust_max
            and all(abs(m) <= lim for m, lim in zip(wrench[1:], limits, strict=True))
        ):
            self.faults["out_of_range"] += 1
            if self.faults["out_of_range"] == 1:
                out.append(
                    Event(
                        "out_of_range_command",
                        f"command {list(wrench)} outside the platform limits (thrust "
                        f"[0, {thrust_max:.3f}] N, moments ±{limits} N m): saturated by "
                        "the dynamics; counted per episode",
                        stamp_ns,
                    )
                )
        return out + self._apply(stamp_ns, wrench)

    def _apply(self, stamp_ns: int, wrench) -> list:
        """Hold `wrench`; in lockstep run the control step's physics ticks."""
        if self.clock_mode == "lockstep":
            self.awaiting_ns = None
            self.applied = (stamp_ns, tuple(wrench))
            self.command = torch.tensor([wrench], dtype=self.dtype)
            out = []
            for _ in range(self.substeps):
                out += self.physics_tick()
                if self.episode is None:
                    break
            return out
        if stamp_ns < self.start_ns:
            self.faults["stale"] += 1
            return []
        self.command = torch.tensor([wrench], dtype=self.dtype)
        sent = self.publish_wall.pop(stamp_ns, None)
        if sent is not None:
            self.latencies_ns.append(self.wall_ns() - sent)
            self.answered.add(stamp_ns)
        return []
