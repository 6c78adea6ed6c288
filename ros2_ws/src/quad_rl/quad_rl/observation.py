"""The RL policy's observation (batched Warp kernel on torch tensors): a body-frame error
representation. tests/oracle/observation_torch.py is the eager-torch oracle.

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
from typing import Any

import torch

from quad_sim.control_interface import Observation
from quad_sim.tasks import HORIZON, ReferenceWindow
from quad_sim.warp_core import KernelModule, array_type, as_dtype, funcs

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


def _build(wp):
    f = funcs(wp)
    wrap, vec3_at, mat3_at = f["wrap"], f["vec3_at"], f["mat3_at"]
    goal_position, goal_velocity = f["com_goal"], f["com_goal_velocity"]

    @wp.kernel
    def observation_kernel(position: Any, velocity: Any, yaw: Any, omega_b: Any, rotation: Any,
                           goals: Any, rate: Any, offset_b: Any, convert: int, horizon: int,
                           out: Any):
        """The observation vector (module docstring) of vehicle i into out[i, :]."""
        i = wp.tid()
        r = wp.vector(offset_b[0], offset_b[1], offset_b[2])
        rot = mat3_at(rotation, i)
        r_bw = wp.transpose(rot)
        p = vec3_at(position, i)
        e_p = r_bw @ (p - goal_position(goals, i, 0, convert, r))
        e_v = r_bw @ (vec3_at(velocity, i) - goal_velocity(goals, rate, i, convert, r))
        c = wp.cos(goals[i, 0, 3])
        s = wp.sin(goals[i, 0, 3])
        zero = type(c)(0.0)
        r_d = wp.matrix_from_rows(wp.vector(c, -s, zero), wp.vector(s, c, zero),
                                  wp.vector(zero, zero, type(c)(1.0)))
        att = r_bw @ r_d
        z_b = wp.vector(rot[2, 0], rot[2, 1], rot[2, 2])      # world z in the body frame
        e_w = vec3_at(omega_b, i) - z_b * rate[i, 3]
        for k in range(3):
            out[i, k] = e_p[k]
            for m in range(3):
                out[i, 3 + 3 * k + m] = att[k, m]
            out[i, 12 + k] = -z_b[k]
            out[i, 15 + k] = e_v[k]
            out[i, 18 + k] = e_w[k]
        for h in range(horizon):
            rel = r_bw @ (goal_position(goals, i, h + 1, convert, r) - p)
            base = 21 + 4 * h
            for k in range(3):
                out[i, base + k] = rel[k]
            out[i, base + 3] = wrap(goals[i, h + 1, 3] - yaw[i])

    @wp.kernel
    def com_reference_kernel(goals: Any, rate: Any, offset_b: Any, out_goals: Any,
                             out_rate: Any):
        """COM reference window of an EE reference (see com_reference)."""
        i = wp.tid()
        r = wp.vector(offset_b[0], offset_b[1], offset_b[2])
        for k in range(goals.shape[1]):
            p = goal_position(goals, i, k, 1, r)
            for m in range(3):
                out_goals[i, k, m] = p[m]
            out_goals[i, k, 3] = goals[i, k, 3]
        v = goal_velocity(goals, rate, i, 1, r)
        for m in range(3):
            out_rate[i, m] = v[m]
        out_rate[i, 3] = rate[i, 3]

    return {"observation": observation_kernel, "com_reference": com_reference_kernel}




_MODULE = KernelModule(_build)
_OBSERVATION = _MODULE.kernel("observation", lambda wp, s: [
    array_type(wp, s, n) for n in (2, 2, 1, 2, 3, 3, 2, 1)] + [wp.int32, wp.int32,
                                                               array_type(wp, s, 2)])
_COM_REFERENCE = _MODULE.kernel("com_reference", lambda wp, s: [
    array_type(wp, s, n) for n in (3, 2, 1, 3, 2)])


def com_reference(reference: ReferenceWindow, ee_offset_b: torch.Tensor) -> ReferenceWindow:
    """Convert an end-effector reference to a COM reference for a level vehicle with the goal yaw:
    p_com = p_ee - R_z(psi_d) r, v_com = v_ee - psi_d' z x (R_z(psi_d) r)."""
    goals, rate = reference.goals, reference.rate
    out_goals, out_rate = torch.empty_like(goals), torch.empty_like(rate)
    if goals.shape[1]:
        _COM_REFERENCE.launch(goals.shape[0], [goals, rate.to(goals.dtype),
                                       ee_offset_b.to(goals.dtype), out_goals, out_rate],
                              goals.dtype, goals.device)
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
            f"observation needs a reference window of {h} future goals, "
            f"got {goals.shape[1] - 1}"
        )
    n, dtype, device = position_w.shape[0], position_w.dtype, position_w.device
    out = torch.empty(n, layout.size, dtype=dtype, device=device)
    offset = (torch.zeros(3, dtype=dtype, device=device) if com_offset_b is None
              else as_dtype(com_offset_b, dtype))
    _OBSERVATION.launch(n, [position_w, velocity_w, as_dtype(yaw, dtype), as_dtype(omega_b, dtype),
                            as_dtype(rotation_wb, dtype), as_dtype(goals, dtype),
                            as_dtype(reference.rate, dtype), offset, int(com_offset_b is not None),
                            h, out], dtype, device)
    return out
