"""The lockstep protocol and episode-event format, as pure code (no rclpy).

Stamps are integer nanoseconds of sim time. An episode, announced on `episode` as JSON, owns the
control grid start_ns + k * control_dt (k = 0..steps); the simulator publishes the state at t_k
and steps when the command stamped t_k arrives."""

import json
from dataclasses import dataclass

CLOCK_MODES = ("realtime", "lockstep")


def dt_ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


@dataclass(frozen=True)
class EpisodeInfo:
    """An episode as announced by the simulator on `episode` (see `episode_event`)."""

    data: dict

    @property
    def episode_id(self) -> int:
        return int(self.data["episode_id"])

    @property
    def start_ns(self) -> int:
        return int(self.data["start_ns"])

    @property
    def control_dt_ns(self) -> int:
        return dt_ns(self.data["control_dt"])

    @property
    def steps(self) -> int:
        return int(self.data["steps"])

    @property
    def end_ns(self) -> int:
        return self.start_ns + self.steps * self.control_dt_ns

    def control_step(self, stamp_ns: int) -> int | None:
        """Control step k of a stamp on this episode's grid (0..steps), else None."""
        offset = stamp_ns - self.start_ns
        if offset < 0 or offset > self.steps * self.control_dt_ns:
            return None
        k, rem = divmod(offset, self.control_dt_ns)
        return int(k) if rem == 0 else None

    def covers(self, stamp_ns: int) -> bool:
        return self.start_ns <= stamp_ns <= self.end_ns


def episode_event(**fields) -> str:
    """JSON text of an episode event (std_msgs/String on `episode`)."""
    return json.dumps(fields, sort_keys=True, allow_nan=False, default=str)


def parse_event(text: str) -> dict:
    return json.loads(text)
