"""Rotation helpers (quad_sim.rotation): conventions (x, y, z, w) and R_wb."""

import math

import torch

from quad_sim.rotation import (
    hat,
    matrix_to_quat,
    quat_to_matrix,
    rot_z,
    vee,
    wrap_angle,
    yaw_of,
    yaw_to_quat,
)

F64 = torch.float64


def random_quats(n, seed=0):
    q = torch.randn(n, 4, generator=torch.Generator().manual_seed(seed), dtype=F64)
    return q / q.norm(dim=1, keepdim=True)


def test_quaternion_matrix_round_trip_and_orthonormality():
    q = random_quats(2000)
    r = quat_to_matrix(q)
    assert torch.allclose(
        r.transpose(1, 2) @ r, torch.eye(3, dtype=F64).expand(2000, 3, 3), atol=1e-14
    )
    assert torch.allclose(torch.linalg.det(r), torch.ones(2000, dtype=F64), atol=1e-14)
    back = matrix_to_quat(r)
    assert (back[:, 3] >= 0).all()
    same = torch.where(q[:, 3:4] < 0, -q, q)  # q and -q are the same rotation
    assert torch.allclose(back, same, atol=1e-12)
    # every branch of the conversion: rotations by ~pi about x, y, z and the identity
    for axis in range(3):
        qa = torch.zeros(1, 4, dtype=F64)
        qa[0, axis], qa[0, 3] = math.cos(0.01), math.sin(0.01)
        assert torch.allclose(matrix_to_quat(quat_to_matrix(qa)), qa, atol=1e-12)


def test_conventions_body_to_world_and_xyzw():
    """A +90 deg yaw maps body x to world y; (x, y, z, w) order; ENU heading."""
    q = torch.tensor([[0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]], dtype=F64)
    r = quat_to_matrix(q)[0]
    assert torch.allclose(
        r @ torch.tensor([1.0, 0, 0], dtype=F64), torch.tensor([0.0, 1, 0], dtype=F64), atol=1e-15
    )
    assert torch.allclose(yaw_to_quat(torch.tensor([math.pi / 2], dtype=F64)), q)
    assert torch.allclose(rot_z(torch.tensor(math.pi / 2, dtype=F64)), r, atol=1e-15)
    yaws = torch.linspace(-3.1, 3.1, 50, dtype=F64)
    assert torch.allclose(yaw_of(quat_to_matrix(yaw_to_quat(yaws))), yaws, atol=1e-12)


def test_hat_vee():
    a = torch.randn(10, 3, dtype=F64)
    b = torch.randn(10, 3, dtype=F64)
    assert torch.allclose((hat(a) @ b.unsqueeze(-1)).squeeze(-1), torch.linalg.cross(a, b))
    assert torch.equal(vee(hat(a)), a)
    assert torch.equal(hat(a), -hat(a).transpose(1, 2))


def test_wrap_angle():
    a = torch.tensor(
        [0.0, math.pi, -math.pi, 3 * math.pi / 2, -3 * math.pi / 2, 7.0, -100.0], dtype=F64
    )
    w = wrap_angle(a)
    assert ((w >= -math.pi) & (w < math.pi)).all()
    assert torch.allclose(torch.cos(w), torch.cos(a)) and torch.allclose(torch.sin(w), torch.sin(a))
    assert w[:5].tolist() == [0.0, -math.pi, -math.pi, -math.pi / 2, math.pi / 2]
