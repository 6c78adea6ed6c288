"""A controller node's control-step bookkeeping as pure code (ControllerNode only wires it).

The session decides which control step is due and with which state and reference; messages are
opaque to it (keyed by their stamp in integer ns). Clock modes, one path (`_due`):

* lockstep: a step is due when the state and the reference stamped t_k (a control step of the
  known episode) have both arrived; anything newer than the known episode waits for its
  `episode` event (which starts the session's next episode: the node resets its controller).
* realtime, trigger 'odom': every state on the control grid, with the latest reference held
  (zero-order hold); trigger 'timer': the timer acts on the latest state.

A state that was already answered and is offered again (the simulator re-sends when a command
may have been lost to late discovery) yields Resend of the last command; the final state of an
episode (k = steps) and intermediate physics steps are never acted on.
"""

from dataclasses import dataclass
from typing import Any

from quad_sim.lockstep import EpisodeInfo

BUFFER = 16
"""States and references kept per stamp while they wait for their partner or episode."""


@dataclass(frozen=True)
class Act:
    """Compute and publish the command for the state stamped stamp_ns, at episode time time_s."""

    stamp_ns: int
    time_s: float
    state: Any
    reference: Any


@dataclass(frozen=True)
class Resend:
    command: Any


@dataclass(frozen=True)
class Reset:
    """A new episode starts: forget the controller's memory (Controller.reset)."""


@dataclass(frozen=True)
class Rejected:
    """An episode this controller cannot run (it does not act until the next one)."""

    reason: str


class ControlSession:
    def __init__(self, clock_mode: str, timer_mode: bool, vehicle_name: str):
        self.lockstep = clock_mode == "lockstep"
        self.timer_mode = timer_mode
        self.vehicle_name = vehicle_name
        self.episode: EpisodeInfo | None = None
        self.states: dict[int, Any] = {}
        self.refs: dict[int, Any] = {}
        self.latest_ref = None
        self.latest_state = None
        self.answered: int | None = None
        self.last_command = None

    # ------------------------------------------------------------------ inputs
    def on_episode(self, data: dict) -> list:
        """A start event: [] (ignored: not newer), [Rejected], or [Reset, the due steps]."""
        if data.get("event") != "start":
            return []
        info = EpisodeInfo(data)
        if self.episode is not None and info.episode_id <= self.episode.episode_id:
            return []
        if data.get("vehicle") != self.vehicle_name:
            self.episode = None
            return [
                Rejected(
                    f"episode {info.episode_id} simulates vehicle "
                    f"'{data.get('vehicle')}' but this controller is for "
                    f"'{self.vehicle_name}': not acting"
                )
            ]
        self.episode = info
        self.answered = None
        self.latest_ref = None
        self.states = {s: m for s, m in self.states.items() if s >= info.start_ns}
        self.refs = {s: m for s, m in self.refs.items() if s >= info.start_ns}
        out = [Reset()]
        for stamp in sorted(self.states):
            out += self._due(stamp)
        return out

    def on_state(self, stamp: int, msg) -> list:
        ep = self.episode
        if ep is not None and ep.covers(stamp) and ep.control_step(stamp) is None:
            return []  # an intermediate physics step
        if self.timer_mode:
            self.latest_state = (stamp, msg)
            return []
        _keep(self.states, stamp, msg)
        return self._due(stamp)

    def on_reference(self, stamp: int, msg) -> list:
        if not self.lockstep:
            if self.episode is not None and self.episode.covers(stamp):
                self.latest_ref = msg
            else:
                _keep(self.refs, stamp, msg)
            return []
        _keep(self.refs, stamp, msg)
        return self._due(stamp)

    def on_timer(self) -> list:
        if self.latest_state is None:
            return []
        stamp, msg = self.latest_state
        self.states = {stamp: msg}
        return self._due(stamp)

    def sent(self, command) -> None:
        """The node published `command` for the last Act."""
        self.last_command = command

    # ------------------------------------------------------------------ deciding
    def _due(self, stamp: int) -> list:
        ep = self.episode
        if ep is None or not ep.covers(stamp):
            return []
        if stamp == self.answered:
            if self.last_command is not None and stamp in self.states:
                # the simulator re-offered a state we answered: our command may not have reached
                # it; sending it again is harmless (the simulator ignores stale stamps)
                self.states.pop(stamp, None)
                return [Resend(self.last_command)]
            return []
        k = ep.control_step(stamp)
        if k is None and not self.timer_mode:
            return []
        if k is not None and k >= ep.steps:
            self.states.pop(stamp, None)
            return []  # the final state of the episode: nothing to command
        state = self.states.get(stamp)
        if state is None:
            return []
        if self.lockstep:
            ref = self.refs.get(stamp)
        else:
            ref = self.latest_ref
            if ref is None:
                # a reference of this episode may have arrived before its episode event
                ref = next(
                    (m for s, m in sorted(self.refs.items(), reverse=True) if ep.covers(s)), None
                )
        if ref is None:
            return []
        if k is None:  # timer trigger: the time of the state
            k = (stamp - ep.start_ns) / ep.control_dt_ns
        self.answered = stamp
        for d in (self.states, self.refs):
            for s in [s for s in d if s <= stamp]:
                del d[s]
        return [Act(stamp, k * float(ep.data["control_dt"]), state, ref)]


def _keep(buffer: dict, stamp: int, msg) -> None:
    buffer[stamp] = msg
    if len(buffer) > BUFFER:
        buffer.pop(min(buffer))
