"""The RL policy's observation (batched Warp kernel on torch tensors, quad_rl.observation_kernels):
a body-frame error representation. tests/oracle/observation_torch.py is the eager-torch oracle.

Base block (21 values, SPEC.md), in this order:

============================  ====  ==========================================================
name                          size  meaning
============================  ====  ==========================================================
``position_error_b``          3     R_BW (p - p_d), m
``attitude_error``            9     R_WB^T R_d, row-major; R_d = R_z(psi_d) (yaw-only goal)
``gravity_b``                 3     R_BW (-z_W): the *unit* direction of gravity in the body
                                    frame ((0, 0, -1) when level). Unit length, not 9.81 m/s^2,
                                    so that it is scaled like the rotation entries.
``velocity_error_b``          3     R_BW (v - v_d), m/s
``omega_error_b``             3     R_BW (omega - omega_d), rad/s; omega_d = (0, 0, psi_d')_W
============================  ====  ==========================================================

Mode ``ff`` appends ``horizon`` (40 values): for k = 1..H (H = 10), R_BW (p_d(t + k dt) - p)
(future goals relative to the vehicle, body frame, m) then wrap(psi_d(t + k dt) - psi) (rad),
as 10 rows of 4, row-major. Mode ``none`` has no horizon (21 values).

p, v are those of the *observed point*: the end-effector (``ee``) or the COM (``com``). The
reference is always that of the task's tracked point (the end-effector of a manipulator); a COM
observer converts it to a COM reference with the same yaw-only construction GC uses:
p_com,d = p_ee,d - R_z(psi_d) r_ee and v_com,d = v_ee,d - psi_d' z_W x (R_z(psi_d) r_ee).
The layout is stored, by name, in every policy file (see ``ObservationLayout``).
"""

from dataclasses import dataclass

import torch

from quad_sim.control_interface import Observation
from quad_sim.state import State
from quad_sim.tasks import CONTROL_DT, HORIZON, ReferenceWindow, Trajectory
from quad_sim.warp_core import Kernel, as_dtype

MODES = ("ff", "none")
POINTS = ("ee", "com")
BASE_FIELDS = (
    ("position_error_b", 3),
    ("attitude_error", 9),
    ("gravity_b", 3),
    ("velocity_error_b", 3),
    ("omega_error_b", 3),
)


@dataclass(frozen=True)
class ObservationLayout:
    """Names and slices of the observation vector (stored in the policy metadata)."""

    mode: str = "ff"
    """'ff' (21 + 4 H values) or 'none' (21 values)."""
    point: str = "ee"
    """Observed point: 'ee' (end-effector) or 'com'. Same thing on a plain quadrotor."""
    horizon: int = HORIZON

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"observation mode must be one of {MODES}, got '{self.mode}'")
        if self.point not in POINTS:
            raise ValueError(f"observed point must be one of {POINTS}, got '{self.point}'")
        if self.horizon < 1:
            raise ValueError(f"horizon must be >= 1, got {self.horizon}")

    @property
    def fields(self) -> tuple[tuple[str, int], ...]:
        extra = (("horizon", 4 * self.horizon),) if self.mode == "ff" else ()
        return BASE_FIELDS + extra

    @property
    def size(self) -> int:
        return sum(n for _, n in self.fields)

    @property
    def slices(self) -> dict[str, slice]:
        out, start = {}, 0
        for name, n in self.fields:
            out[name] = slice(start, start + n)
            start += n
        return out

    def to_dict(self) -> dict:
        return {
            "mode": self.mode,
            "point": self.point,
            "horizon": self.horizon,
            "size": self.size,
            "fields": [[name, s.start, s.stop] for name, s in self.slices.items()],
        }

    @staticmethod
    def from_dict(data: dict) -> "ObservationLayout":
        layout = ObservationLayout(data["mode"], data["point"], int(data["horizon"]))
        stored = [list(f) for f in data.get("fields", [])]
        expected = layout.to_dict()["fields"]
        if stored and stored != expected:
            raise ValueError(
                f"policy observation layout {stored} differs from this code's {expected}"
            )
        return layout

    def split(self, obs: torch.Tensor) -> dict[str, torch.Tensor]:
        """Named views of an observation batch (N, size)."""
        return {name: obs[:, s] for name, s in self.slices.items()}


def _kernels():
    from quad_rl import observation_kernels

    return observation_kernels


_OBSERVATION = Kernel(lambda: _kernels().observation_kernel)
_ENV_OBSERVATION = Kernel(lambda: _kernels().env_observation_kernel)
_COM_REFERENCE = Kernel(lambda: _kernels().com_reference_kernel)


def com_reference(reference: ReferenceWindow, ee_offset_b: torch.Tensor) -> ReferenceWindow:
    """Convert an end-effector reference to a COM reference for a level vehicle with the goal yaw:
    p_com = p_ee - R_z(psi_d) r, v_com = v_ee - psi_d' z x (R_z(psi_d) r)."""
    goals, rate = reference.goals, reference.rate
    out_goals, out_rate = torch.empty_like(goals), torch.empty_like(rate)
    if goals.shape[1]:
        _COM_REFERENCE.launch(
            goals.shape[0],
            goals.dtype,
            goals.device,
            goals=goals,
            rate=rate.to(goals.dtype),
            offset_b=ee_offset_b.to(goals.dtype),
            out_goals=out_goals,
            out_rate=out_rate,
        )
    return ReferenceWindow(out_goals, out_rate)


def build_observation(
    observation: Observation, layout: ObservationLayout, ee_offset_b: torch.Tensor
) -> torch.Tensor:
    """The policy input (N, layout.size) for the observed point.

    ee_offset_b: (3,) end-effector offset of the vehicle (body frame, m), used to convert the
    end-effector reference to a COM reference when a manipulator's COM is observed. The window
    must hold at least layout.horizon future goals in mode 'ff'."""
    if layout.point == "ee":
        point = observation.ee
        convert = False
    else:
        point = observation.com
        convert = bool(ee_offset_b.abs().sum() > 0)
    return observation_from_point(
        point.position_w,
        point.velocity_w,
        point.yaw,
        observation.state.omega_b,
        point.rotation_wb,
        observation.reference,
        layout,
        ee_offset_b if convert else None,
    )


def observation_from_point(
    position_w,
    velocity_w,
    yaw,
    omega_b,
    rotation_wb,
    reference: ReferenceWindow,
    layout: ObservationLayout,
    com_offset_b: torch.Tensor | None = None,
) -> torch.Tensor:
    """Core of `build_observation` on plain tensors (N, .) of the observed point.

    com_offset_b: if given (3,), the reference is that of the end-effector at this offset and is
    converted to the COM reference inside the kernel (`com_reference`)."""
    goals = reference.goals
    h = layout.horizon if layout.mode == "ff" else 0
    if goals.shape[1] < h + 1:
        raise ValueError(
            f"observation needs a reference window of {h} future goals, got {goals.shape[1] - 1}"
        )
    n, dtype, device = position_w.shape[0], position_w.dtype, position_w.device
    out = torch.empty(n, layout.size, dtype=dtype, device=device)
    offset = (
        torch.zeros(3, dtype=dtype, device=device)
        if com_offset_b is None
        else as_dtype(com_offset_b, dtype)
    )
    _OBSERVATION.launch(
        n,
        dtype,
        device,
        position=position_w,
        velocity=velocity_w,
        yaw=as_dtype(yaw, dtype),
        omega_b=as_dtype(omega_b, dtype),
        rotation=as_dtype(rotation_wb, dtype),
        goals=as_dtype(goals, dtype),
        rate=as_dtype(reference.rate, dtype),
        offset_b=offset,
        convert=int(com_offset_b is not None),
        horizon=h,
        out=out,
    )
    return out


def observation_at(
    state: State,
    trajectory: Trajectory,
    t: torch.Tensor,
    layout: ObservationLayout,
    ee_offset_b: torch.Tensor,
    dt: float = CONTROL_DT,
) -> torch.Tensor:
    """build_observation(observe(state, ee_offset_b, trajectory.window(t, h, dt), t), layout,
    ee_offset_b) in one launch (the RL environment's observation; h = layout.horizon in mode
    'ff', else 0): (N, layout.size), times t (N,) s."""
    x = state.position_w
    n, dtype, device = x.shape[0], x.dtype, x.device
    h = layout.horizon if layout.mode == "ff" else 0
    manipulator = bool(ee_offset_b.abs().sum() > 0)
    ee = as_dtype(ee_offset_b, dtype)
    zeros = torch.zeros(3, dtype=dtype, device=device)
    convert = layout.point == "com" and manipulator
    out = torch.empty(n, layout.size, dtype=dtype, device=device)
    _ENV_OBSERVATION.launch(
        n,
        dtype,
        device,
        **trajectory.kernel_args(),
        t=t,
        horizon=h,
        dt=float(dt),
        **state.kernel_args(),
        point_b=ee if layout.point == "ee" else zeros,
        offset_b=ee if convert else zeros,
        convert=int(convert),
        goals=torch.empty(n, h + 1, 4, dtype=dtype, device=device),
        rate=torch.empty(n, 4, dtype=dtype, device=device),
        out=out,
    )
    return out
