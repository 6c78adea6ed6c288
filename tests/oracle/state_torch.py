"""Test oracle: the former eager-torch point kinematics and quaternion -> matrix (not a
production path)."""

import torch

from quad_sim.state import PointState, State


def quat_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternions (..., 4) as (x, y, z, w) -> rotation matrices (..., 3, 3)."""
    x, y, z, w = q.unbind(-1)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    return torch.stack(
        (
            torch.stack((1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)), -1),
            torch.stack((2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)), -1),
            torch.stack((2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)), -1),
        ),
        -2,
    )


def point_state(state: State, offset_b: torch.Tensor) -> PointState:
    """p = p_com + R r, v = v_com + R (omega_b x r), omega_w = R omega_b, yaw of R."""
    rot = quat_to_matrix(state.quaternion_wb)
    offset = offset_b.expand_as(state.omega_b)
    position = state.position_w + (rot @ offset.unsqueeze(-1)).squeeze(-1)
    velocity = state.velocity_w + (
        rot @ torch.linalg.cross(state.omega_b, offset).unsqueeze(-1)
    ).squeeze(-1)
    omega_w = (rot @ state.omega_b.unsqueeze(-1)).squeeze(-1)
    return PointState(position, velocity, torch.atan2(rot[..., 1, 0], rot[..., 0, 0]), omega_w, rot)
