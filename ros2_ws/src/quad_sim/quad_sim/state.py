"""Batched vehicle state and the per-vehicle physical constants the dynamics use."""

from dataclasses import dataclass, fields

import torch

from quad_sim.rotation import quat_to_matrix
from quad_sim.vehicles import GRAVITY, VehicleParams
from quad_sim.warp_core import Kernel, as_dtype


@dataclass(frozen=True)
class State:
    """State of N vehicles (COM). Leading dimension N everywhere."""

    position_w: torch.Tensor
    """COM position in the world frame (N, 3), m."""
    velocity_w: torch.Tensor
    """COM velocity in the world frame (N, 3), m/s."""
    quaternion_wb: torch.Tensor
    """Attitude body -> world (N, 4), (x, y, z, w), unit norm."""
    omega_b: torch.Tensor
    """Angular velocity in the body frame (N, 3), rad/s."""
    rotor_speed: torch.Tensor
    """Actual rotor speeds (N, 4), rad/s (Realistic dynamics; Simple carries them unchanged)."""
    failed: torch.Tensor
    """(N,) bool: the vehicle received a non-finite command or reached a non-finite state;
    its state is frozen from then on."""

    @property
    def rotation_wb(self) -> torch.Tensor:
        """R_wb (N, 3, 3)."""
        return quat_to_matrix(self.quaternion_wb)

    @property
    def num(self) -> int:
        return self.position_w.shape[0]

    def kernel_args(self, rotor: bool = False) -> dict:
        """The rigid-body fields as the kernels name them (position, velocity, quaternion,
        omega); with rotor, also rotor and failed (the integrators' inputs)."""
        args = dict(
            position=self.position_w,
            velocity=self.velocity_w,
            quaternion=self.quaternion_wb,
            omega=self.omega_b,
        )
        if rotor:
            args.update(rotor=self.rotor_speed, failed=self.failed)
        return args

    def index(self, idx) -> "State":
        """Sub-batch (any torch index along the leading dimension)."""
        return State(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    def to(self, device=None, dtype=None) -> "State":
        return State(
            **{
                f.name: (
                    getattr(self, f.name).to(device=device)
                    if f.name == "failed"
                    else getattr(self, f.name).to(device=device, dtype=dtype)
                )
                for f in fields(self)
            }
        )


def make_state(position_w, velocity_w, quaternion_wb, omega_b, rotor_speed=None) -> State:
    """A State from tensors of shape (N, .); rotor speeds default to zero."""
    n = position_w.shape[0]
    if rotor_speed is None:
        rotor_speed = position_w.new_zeros(n, 4)
    failed = torch.zeros(n, dtype=torch.bool, device=position_w.device)
    return State(
        position_w,
        velocity_w,
        quaternion_wb / quaternion_wb.norm(dim=-1, keepdim=True),
        omega_b,
        rotor_speed,
        failed,
    )


DR_FACTORS = ("mass", "inertia_xx", "inertia_yy", "inertia_zz", "thrust_to_weight")
"""The physical constants domain randomisation scales, each by its own factor (SPEC.md)."""


@dataclass(frozen=True)
class Plant:
    """Physical constants of N vehicles as tensors (possibly domain-randomised)."""

    mass: torch.Tensor
    """(N,) kg."""
    inertia: torch.Tensor
    """(N, 3) principal moments, kg m^2."""
    max_thrust: torch.Tensor
    """(N,) maximum collective thrust, N."""
    thrust_coefficient: torch.Tensor
    """(N,) k_t, N s^2/rad^2."""
    moment_limits: torch.Tensor
    """(3,) symmetric body-moment limits, N m."""
    allocation_unit: torch.Tensor
    """(4, 4) allocation matrix divided by k_t: [f, Mx, My, Mz] = k_t * A_unit @ Omega^2."""
    allocation_unit_inv: torch.Tensor
    """(4, 4) inverse of allocation_unit."""
    max_rotor_speed: float
    """Omega_max, rad/s."""
    motor_time_constant: float
    """tau_m, s."""
    ee_offset_b: torch.Tensor
    """(3,) end-effector offset from the COM in the body frame, m."""

    @property
    def num(self) -> int:
        return self.mass.shape[0]

    def hover_rotor_speed(self) -> torch.Tensor:
        """(N, 4) rotor speeds that hold the weight (rad/s)."""
        w = torch.sqrt(self.mass * GRAVITY / (4 * self.thrust_coefficient))
        return w[:, None].expand(-1, 4).clone()


def make_plant(
    vehicle: VehicleParams,
    num: int,
    scale: torch.Tensor | None = None,
    device=None,
    dtype=torch.float32,
) -> Plant:
    """Plant tensors for `num` copies of `vehicle`.

    scale: optional (num, 5) multiplicative factors for (mass, J_xx, J_yy, J_zz,
    thrust-to-weight), each drawn independently by domain randomisation (`DR_FACTORS`). k_t
    follows the randomised maximum thrust; the rotor geometry (arm length, k_m/k_t) stays
    nominal."""
    kw = dict(device=device, dtype=dtype)
    if scale is None:
        scale = torch.ones(num, len(DR_FACTORS), **kw)
    if scale.shape != (num, len(DR_FACTORS)):
        raise ValueError(
            f"DR scale must have shape ({num}, {len(DR_FACTORS)}) for the factors "
            f"{DR_FACTORS}, got {tuple(scale.shape)}"
        )
    scale = scale.to(**kw)
    mass = vehicle.mass * scale[:, 0]
    inertia = torch.tensor(vehicle.inertia, **kw) * scale[:, 1:4]
    max_thrust = vehicle.thrust_to_weight * scale[:, 4] * mass * GRAVITY
    k_t = max_thrust / (4 * vehicle.max_rotor_speed**2)
    arm, c = vehicle.arm_length, vehicle.drag_ratio
    unit = torch.tensor(
        [[1.0, 1.0, 1.0, 1.0], [0.0, -arm, 0.0, arm], [arm, 0.0, -arm, 0.0], [-c, c, -c, c]],
        dtype=torch.float64,
    )
    return Plant(
        mass=mass,
        inertia=inertia,
        max_thrust=max_thrust,
        thrust_coefficient=k_t,
        moment_limits=torch.tensor(vehicle.moment_limits, **kw),
        allocation_unit=unit.to(**kw),
        allocation_unit_inv=torch.linalg.inv(unit).to(**kw),
        max_rotor_speed=vehicle.max_rotor_speed,
        motor_time_constant=vehicle.motor_time_constant,
        ee_offset_b=torch.tensor(vehicle.ee_offset, **kw),
    )


@dataclass(frozen=True)
class PointState:
    """Kinematics of a tracked point (COM or end-effector) of N vehicles, world frame."""

    position_w: torch.Tensor
    """(N, 3) m."""
    velocity_w: torch.Tensor
    """(N, 3) m/s."""
    yaw: torch.Tensor
    """(N,) heading of the body x axis, rad."""
    omega_w: torch.Tensor
    """(N, 3) angular velocity in the world frame, rad/s."""
    rotation_wb: torch.Tensor
    """(N, 3, 3) body attitude."""


def _kernels():
    from quad_sim import state_kernels

    return state_kernels


_POINT = Kernel(lambda: _kernels().point_kernel)


def point_state(state: State, offset_b: torch.Tensor) -> PointState:
    """Kinematics of the point at `offset_b` (3,) (body frame, m) from the COM:
    p = p_com + R r, v = v_com + R (omega_b x r) (one Warp kernel, quad_sim.state_kernels)."""
    x = state.position_w
    n, dtype = x.shape[0], x.dtype
    out = torch.empty(n, 19, dtype=dtype, device=x.device)
    _POINT.launch(
        n,
        dtype,
        x.device,
        **state.kernel_args(),
        offset_b=as_dtype(offset_b, dtype),
        out=out,
    )
    return PointState(
        out[:, 0:3], out[:, 3:6], out[:, 6], out[:, 7:10], out[:, 10:19].unflatten(1, (3, 3))
    )
