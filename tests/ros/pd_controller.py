"""A tiny PD hover/tracking controller for the ROS tests, through the shared Controller protocol
(it stands in for GC and RL where the test is about the ROS plumbing, not the control law)."""

import torch

from quad_sim.control_interface import Observation
from quad_sim.rotation import vee
from quad_sim.vehicles import GRAVITY, VehicleParams


class PDController:
    """Position PD + attitude PD (geometric attitude error); no memory. A `bad` mode emits NaN
    commands from control step `bad_from` on (fault tests)."""

    def __init__(
        self, vehicle: VehicleParams, dtype=torch.float64, bad: str = "", bad_from: int = 0
    ):
        self.mass = vehicle.mass
        self.inertia = torch.tensor(vehicle.inertia, dtype=dtype)
        self.dtype = dtype
        self.bad, self.bad_from = bad, bad_from

    def reset(self, mask: torch.Tensor) -> None:
        return None

    def act(self, obs: Observation) -> torch.Tensor:
        s, ref = obs.state, obs.reference
        e_p = s.position_w - ref.position
        e_v = s.velocity_w - ref.velocity
        acc = -4.0 * e_p - 3.0 * e_v
        acc = torch.cat((acc[:, :2], acc[:, 2:] + GRAVITY), 1)
        rot = s.rotation_wb
        thrust = self.mass * (acc * rot[:, :, 2]).sum(1)
        b3 = acc / acc.norm(dim=1, keepdim=True)
        yaw = ref.yaw
        c = torch.stack((torch.cos(yaw), torch.sin(yaw), torch.zeros_like(yaw)), 1)
        b2 = torch.linalg.cross(b3, c)
        b2 = b2 / b2.norm(dim=1, keepdim=True)
        rd = torch.stack((torch.linalg.cross(b2, b3), b2, b3), 2)
        e_r = 0.5 * vee(rd.transpose(1, 2) @ rot - rot.transpose(1, 2) @ rd)
        moments = self.inertia * (-150.0 * e_r - 20.0 * s.omega_b)
        out = torch.cat((thrust[:, None], moments), 1)
        step = int(round(float(obs.time[0]) / 0.02))
        if self.bad and step >= self.bad_from:
            out = out.clone()
            out[:, 0] = float("nan") if self.bad == "nan" else 1e6
        return out


def make(vehicle, dtype):
    return PDController(vehicle, dtype)


def make_nan(vehicle, dtype):
    return PDController(vehicle, dtype, bad="nan", bad_from=5)


def make_huge(vehicle, dtype):
    return PDController(vehicle, dtype, bad="huge", bad_from=5)


class _Crash(PDController):
    def act(self, obs):
        if float(obs.time[0]) >= 0.2:
            raise RuntimeError("controller crashed on purpose (test)")
        return super().act(obs)


def make_crash(vehicle, dtype):
    return _Crash(vehicle, dtype)


class _Slow(PDController):
    """Answers every control step 45 ms late: in real time (20 ms period) most commands miss
    their control step."""

    def act(self, obs):
        import time

        time.sleep(0.045)
        return super().act(obs)


def make_slow(vehicle, dtype):
    return _Slow(vehicle, dtype)
