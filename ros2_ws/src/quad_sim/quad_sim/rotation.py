"""Batched rotation helpers (torch). Quaternions are (x, y, z, w) as in geometry_msgs;
rotation matrices map body vectors to the world frame (R_wb). quat_to_matrix is the Warp
function the kernels use (quad_sim.kernel_maths), launched on any leading shape."""

import math

import torch

from quad_sim.warp_core import Kernel


def hat(v: torch.Tensor) -> torch.Tensor:
    """Skew matrix of vectors v (..., 3) -> (..., 3, 3), hat(a) @ b = a x b."""
    x, y, z = v.unbind(-1)
    o = torch.zeros_like(x)
    return torch.stack(
        (torch.stack((o, -z, y), -1), torch.stack((z, o, -x), -1), torch.stack((-y, x, o), -1)),
        -2,
    )


def vee(m: torch.Tensor) -> torch.Tensor:
    """Inverse of hat for skew matrices (..., 3, 3) -> (..., 3)."""
    return torch.stack((m[..., 2, 1], m[..., 0, 2], m[..., 1, 0]), -1)


def _matrix_kernel():
    from quad_sim import state_kernels

    return state_kernels.matrix_kernel


_MATRIX = Kernel(_matrix_kernel)


def quat_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternions (..., 4) as (x, y, z, w) -> rotation matrices (..., 3, 3)."""
    flat = q.reshape(-1, 4)
    out = torch.empty(flat.shape[0], 3, 3, dtype=q.dtype, device=q.device)
    _MATRIX.launch(flat.shape[0], q.dtype, q.device, q=flat, out=out)
    return out.reshape(*q.shape[:-1], 3, 3)


def matrix_to_quat(r: torch.Tensor) -> torch.Tensor:
    """Rotation matrices (..., 3, 3) -> unit quaternions (..., 4) (x, y, z, w), w >= 0.

    Uses the numerically stable branch per element (largest diagonal term)."""
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    trace = m00 + m11 + m22
    cands = torch.stack(
        (
            torch.stack(
                (
                    r[..., 2, 1] - r[..., 1, 2],
                    r[..., 0, 2] - r[..., 2, 0],
                    r[..., 1, 0] - r[..., 0, 1],
                    1 + trace,
                ),
                -1,
            ),
            torch.stack(
                (
                    1 + m00 - m11 - m22,
                    r[..., 0, 1] + r[..., 1, 0],
                    r[..., 0, 2] + r[..., 2, 0],
                    r[..., 2, 1] - r[..., 1, 2],
                ),
                -1,
            ),
            torch.stack(
                (
                    r[..., 0, 1] + r[..., 1, 0],
                    1 - m00 + m11 - m22,
                    r[..., 1, 2] + r[..., 2, 1],
                    r[..., 0, 2] - r[..., 2, 0],
                ),
                -1,
            ),
            torch.stack(
                (
                    r[..., 0, 2] + r[..., 2, 0],
                    r[..., 1, 2] + r[..., 2, 1],
                    1 - m00 - m11 + m22,
                    r[..., 1, 0] - r[..., 0, 1],
                ),
                -1,
            ),
        ),
        -2,
    )
    choice = torch.stack((trace, m00, m11, m22), -1).argmax(-1)
    q = torch.take_along_dim(cands, choice[..., None, None].expand(*choice.shape, 1, 4), -2)
    q = q.squeeze(-2)
    q = q / q.norm(dim=-1, keepdim=True)
    return torch.where(q[..., 3:4] < 0, -q, q)


def yaw_to_quat(yaw: torch.Tensor) -> torch.Tensor:
    """Level attitude with heading yaw (rad) -> quaternion (..., 4)."""
    zero = torch.zeros_like(yaw)
    return torch.stack((zero, zero, torch.sin(yaw / 2), torch.cos(yaw / 2)), -1)


def rot_z(yaw: torch.Tensor) -> torch.Tensor:
    """Rotation about world z by yaw (rad) -> (..., 3, 3)."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    o, i = torch.zeros_like(yaw), torch.ones_like(yaw)
    return torch.stack(
        (torch.stack((c, -s, o), -1), torch.stack((s, c, o), -1), torch.stack((o, o, i), -1)), -2
    )


def yaw_of(r: torch.Tensor) -> torch.Tensor:
    """Heading (rad) of rotations (..., 3, 3): angle of the body x axis in the world xy plane."""
    return torch.atan2(r[..., 1, 0], r[..., 0, 0])


def wrap_angle(a: torch.Tensor) -> torch.Tensor:
    """Wrap angles (rad) to [-pi, pi)."""
    return torch.remainder(a + math.pi, 2 * math.pi) - math.pi
