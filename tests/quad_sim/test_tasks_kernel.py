"""The reference kernels (Trajectory.derivatives / window) against the eager-torch oracle."""

import pytest
import torch

from quad_sim.episodes import make_episodes
from tests.oracle import tasks_torch as oracle
from tests.oracle.compare import relative_error


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-13), (torch.float32, 2e-6)])
@pytest.mark.parametrize("task", ["lissajous", "hover"])
def test_derivatives_and_window_match_the_oracle(task, dtype, tol):
    traj = make_episodes(task, 0, range(200), purpose="val", dtype=dtype).trajectory
    t = torch.linspace(0.0, 10.0, 200, dtype=dtype)
    for order in (0, 1, 4):
        assert relative_error(traj.derivatives(t, order), oracle.derivatives(traj, t, order)) <= tol
    for horizon in (0, 10):
        a, b = traj.window(t, horizon), oracle.window(traj, t, horizon)
        assert a.goals.shape == b.goals.shape == (200, horizon + 1, 4)
        assert relative_error(a.goals, b.goals) <= tol
        assert relative_error(a.rate, b.rate) <= tol
    scalar = traj.window(2.5)
    assert relative_error(scalar.goals, oracle.window(traj, 2.5).goals) <= tol
