"""A cascaded PID with an attitude P-loop on Euler angles: the classic flight-firmware design,
as a third controller beside the GC and the RL policy (docs/your_controller.md).

Outer loop (world frame, the tracked point: the end-effector of a manipulator, else the COM):

    a_des = kp (p_d - p) + kd (v_d - v) + ki int(p_d - p) dt + ff a_d

with a_d the reference acceleration fitted from the horizon g(t + k dt), k = 0..H (the same
future-reference information the GC gets, SPEC.md 'FF'; none in mode 'none' or with H < 2),
the integral clamped to +-i_limit (m s) and the tilt to max_tilt. a_des + g z_W gives the
desired roll and pitch (ZYX Euler angles in the current heading's frame) and the collective
thrust T = m (g + a_z) / (cos(roll) cos(pitch)).

Inner loop (body frame): an attitude P on the Euler-angle errors plus a rate D,

    M = J (katt e_euler - krate (omega - omega_ff)),    omega_ff = (0, 0, dpsi_d),

thrust clipped to [0, T_max] and moments to the vehicle's limits. Batched over N vehicles in
torch (any dtype and device); memory: the position integral (N, 3).
"""

import math

import torch

from quad_sim.control_interface import Observation
from quad_sim.rotation import wrap_angle
from quad_sim.tasks import CONTROL_DT
from quad_sim.vehicles import GRAVITY, VehicleParams

GAINS = {
    "kp_xy": 6.0,
    "kp_z": 8.0,  # 1/s^2
    "kd_xy": 4.0,
    "kd_z": 5.0,  # 1/s
    "ki_xy": 0.3,
    "ki_z": 0.6,  # 1/s^3
    "katt_xy": 150.0,
    "katt_z": 20.0,  # 1/s^2 (angular acceleration per rad)
    "krate_xy": 20.0,
    "krate_z": 6.0,  # 1/s
    "ff": 1.0,  # share of the horizon's acceleration fed forward
    "max_tilt": 1.0,  # rad
    "i_limit": 0.5,  # m s, per axis
}
"""Hand-set defaults (stable on both vehicles; tune them with training.tune)."""


def acceleration_weights(horizon: int, dt: float) -> torch.Tensor:
    """(H+1,) weights w with sum_k w_k g(t + k dt) = the second derivative at t of the
    least-squares quadratic through the H+1 horizon points (m/s^2 per m)."""
    t = torch.arange(horizon + 1, dtype=torch.float64) * dt
    basis = torch.stack((torch.ones_like(t), t, 0.5 * t * t), 1)
    return torch.linalg.pinv(basis)[2]


def euler_zyx(rot: torch.Tensor) -> torch.Tensor:
    """(N, 3) roll, pitch, yaw (rad) of R_wb = Rz(yaw) Ry(pitch) Rx(roll), (N, 3, 3)."""
    roll = torch.atan2(rot[:, 2, 1], rot[:, 2, 2])
    pitch = -torch.asin(rot[:, 2, 0].clamp(-1.0, 1.0))
    yaw = torch.atan2(rot[:, 1, 0], rot[:, 0, 0])
    return torch.stack((roll, pitch, yaw), 1)


class CascadedPID:
    """Batched cascaded PID (module docstring); gains are floats, units as in GAINS."""

    def __init__(self, vehicle: VehicleParams, dtype=torch.float32, device="cpu", **gains):
        unknown = set(gains) - set(GAINS)
        if unknown:
            raise ValueError(f"CascadedPID: unknown gain(s) {sorted(unknown)}")
        g = GAINS | gains
        for name, value in g.items():
            if not (math.isfinite(float(value)) and float(value) >= 0):
                raise ValueError(
                    f"CascadedPID: gain '{name}' must be a finite number >= 0, got {value}"
                )
        if not 0 < g["max_tilt"] < math.pi / 2:
            raise ValueError(f"CascadedPID: max_tilt must be in (0, pi/2) rad, got {g['max_tilt']}")
        self.gains = {k: float(v) for k, v in g.items()}
        self.dtype, self.device = dtype, torch.device(device)

        def vec(xy, z):
            return torch.tensor([g[xy], g[xy], g[z]], dtype=dtype, device=self.device)

        self.kp, self.kd, self.ki = vec("kp_xy", "kp_z"), vec("kd_xy", "kd_z"), vec("ki_xy", "ki_z")
        self.katt, self.krate = vec("katt_xy", "katt_z"), vec("krate_xy", "krate_z")
        self.mass = vehicle.mass
        self.inertia = torch.tensor(vehicle.inertia, dtype=dtype, device=self.device)
        self.max_thrust = vehicle.max_thrust
        self.moment_limits = torch.tensor(vehicle.moment_limits, dtype=dtype, device=self.device)
        self._weights = {}
        self.integral = torch.zeros(0, 3, dtype=dtype, device=self.device)
        """(N, 3) int(p_d - p) dt, m s (world)."""

    def reset(self, mask: torch.Tensor) -> None:
        mask = mask.to(self.device)
        if self.integral.shape[0] != mask.shape[0]:
            self.integral = torch.zeros(mask.shape[0], 3, dtype=self.dtype, device=self.device)
        self.integral[mask] = 0.0

    def _reference_acceleration(self, goals: torch.Tensor) -> torch.Tensor:
        horizon = goals.shape[1] - 1
        if horizon < 2 or self.gains["ff"] == 0:
            return torch.zeros_like(goals[:, 0, :3])
        if horizon not in self._weights:
            self._weights[horizon] = acceleration_weights(horizon, CONTROL_DT).to(
                self.device, self.dtype
            )
        return torch.einsum("k,nkd->nd", self._weights[horizon], goals[:, :, :3])

    def act(self, obs: Observation) -> torch.Tensor:
        ref, point = obs.reference, obs.ee
        n = point.position_w.shape[0]
        if self.integral.shape[0] != n:
            self.integral = torch.zeros(n, 3, dtype=self.dtype, device=self.device)
        g = self.gains
        e_p = ref.position - point.position_w
        e_v = ref.velocity - point.velocity_w
        self.integral = (self.integral + e_p * CONTROL_DT).clamp(-g["i_limit"], g["i_limit"])
        acc = (
            self.kp * e_p
            + self.kd * e_v
            + self.ki * self.integral
            + g["ff"] * self._reference_acceleration(ref.goals)
        )
        lift = (acc[:, 2] + GRAVITY).clamp(min=0.2 * GRAVITY)  # never ask to fall freely
        horizontal = acc[:, :2]
        limit = lift * math.tan(g["max_tilt"])
        norm = horizontal.norm(dim=1).clamp(min=1e-12)
        horizontal = horizontal * (limit / norm).clamp(max=1.0)[:, None]

        rot = obs.state.rotation_wb
        euler = euler_zyx(rot)
        cos_y, sin_y = torch.cos(euler[:, 2]), torch.sin(euler[:, 2])
        forward = cos_y * horizontal[:, 0] + sin_y * horizontal[:, 1]
        left = -sin_y * horizontal[:, 0] + cos_y * horizontal[:, 1]
        total = torch.sqrt(forward**2 + left**2 + lift**2)
        roll_d = torch.asin((-left / total).clamp(-1.0, 1.0))
        pitch_d = torch.atan2(forward, lift)
        thrust = self.mass * lift / (torch.cos(euler[:, 0]) * torch.cos(euler[:, 1])).clamp(min=0.5)

        e_euler = torch.stack(
            (roll_d - euler[:, 0], pitch_d - euler[:, 1], wrap_angle(ref.yaw - euler[:, 2])), 1
        )
        omega_ff = torch.zeros_like(e_euler)
        omega_ff[:, 2] = ref.yaw_rate
        moments = self.inertia * (self.katt * e_euler - self.krate * (obs.state.omega_b - omega_ff))
        moments = torch.maximum(torch.minimum(moments, self.moment_limits), -self.moment_limits)
        return torch.cat((thrust.clamp(0.0, self.max_thrust)[:, None], moments), 1)


MODES = ("ff", "none")
"""Reference information (SPEC.md): 'ff' feeds the horizon's acceleration forward (times ff),
'none' uses g(t) and g'(t) only."""


def make_controller(
    vehicle: VehicleParams,
    dtype=torch.float32,
    device="cpu",
    *,
    mode="ff",
    kp_xy=6.0,
    kp_z=8.0,
    kd_xy=4.0,
    kd_z=5.0,
    ki_xy=0.3,
    ki_z=0.6,
    katt_xy=150.0,
    katt_z=20.0,
    krate_xy=20.0,
    krate_z=6.0,
    ff=1.0,
    max_tilt=1.0,
    i_limit=0.5,
) -> CascadedPID:
    """The factory (quad_sim.controller_factory), `factory:examples.cascaded_pid:make_controller`:
    every gain a keyword (defaults: GAINS), so a parameter file's unknown name is refused;
    `mode` (MODES) is the reference information (training.tune --mode)."""
    if mode not in MODES:
        raise ValueError(f"CascadedPID: mode must be one of {MODES}, got {mode!r}")
    gains = dict(
        kp_xy=kp_xy,
        kp_z=kp_z,
        kd_xy=kd_xy,
        kd_z=kd_z,
        ki_xy=ki_xy,
        ki_z=ki_z,
        katt_xy=katt_xy,
        katt_z=katt_z,
        krate_xy=krate_xy,
        krate_z=krate_z,
        ff=ff if mode == "ff" else 0.0,
        max_tilt=max_tilt,
        i_limit=i_limit,
    )
    return CascadedPID(vehicle, dtype, device, **gains)
