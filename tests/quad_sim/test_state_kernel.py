"""Point kinematics and quaternion -> matrix kernels against the eager-torch oracle."""

import pytest
import torch

from quad_sim.rotation import quat_to_matrix
from quad_sim.state import make_state, point_state
from tests.oracle import state_torch as oracle
from tests.oracle.compare import relative_error


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-14), (torch.float32, 2e-6)])
def test_point_state_and_rotation_match_the_oracle(dtype, tol):
    g = torch.Generator().manual_seed(0)

    def rnd(*shape):
        return torch.randn(*shape, generator=g, dtype=torch.float64).to(dtype)

    state = make_state(rnd(100, 3), rnd(100, 3), rnd(100, 4), rnd(100, 3))
    offset = torch.tensor([0.03, 0.16, -0.02], dtype=dtype)
    a, b = point_state(state, offset), oracle.point_state(state, offset)
    for name in ("position_w", "velocity_w", "yaw", "omega_w", "rotation_wb"):
        assert relative_error(getattr(a, name), getattr(b, name)) <= tol, name
    q = rnd(5, 7, 4)
    q = q / q.norm(dim=-1, keepdim=True)
    assert quat_to_matrix(q).shape == (5, 7, 3, 3)
    assert relative_error(quat_to_matrix(q), oracle.quat_to_matrix(q)) <= tol
