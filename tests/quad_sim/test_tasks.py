"""Reference trajectories (quad_sim.tasks): analytic derivatives against autograd, the horizon
window, and the task ranges of SPEC.md."""

import math

import pytest
import torch

from quad_sim.episodes import make_episodes
from quad_sim.tasks import (
    CONTROL_DT,
    EPISODE_STEPS,
    HORIZON,
    HOVER,
    LISSAJOUS,
    Trajectory,
    get_task,
)
from tests.oracle.tasks_torch import at as torch_at

PI = math.pi


def lissajous(n=64, dtype=torch.float64):
    return make_episodes("lissajous", seed=7, indices=range(n), dtype=dtype).trajectory


def autograd_derivatives(traj: Trajectory, t: torch.Tensor, order: int) -> list[torch.Tensor]:
    """[g, g', ..., g^(order)] (each (N, 4)) by repeated autograd of g(t) = A sin(w t + phi) +
    delta written in torch (tests/oracle/tasks_torch.py: the Warp kernels of Trajectory have no
    torch autograd), so the analytic derivative kernels are checked against an independent
    differentiation."""
    t = t.clone().requires_grad_(True)
    out = [torch_at(traj, t)]
    for _ in range(order):
        prev = out[-1]
        grads = [torch.autograd.grad(prev[:, c].sum(), t, create_graph=True)[0] for c in range(4)]
        out.append(torch.stack(grads, 1))
    return out


def test_protocol_constants():
    assert HORIZON == 10
    assert CONTROL_DT == 0.02
    assert EPISODE_STEPS == 500  # 10 s at 50 Hz


def test_analytic_derivatives_match_autograd():
    """Position up to the 4th derivative (snap) and yaw up to the 2nd, at random times."""
    traj = lissajous()
    t = torch.rand(64, generator=torch.Generator().manual_seed(0), dtype=torch.float64) * 10
    analytic = traj.derivatives(t, 4)
    assert analytic.shape == (64, 5, 4)
    auto = autograd_derivatives(traj, t, 4)
    for n in range(5):
        assert torch.allclose(analytic[:, n, :3], auto[n][:, :3], atol=1e-10, rtol=1e-10), n
    for n in range(3):
        assert torch.allclose(analytic[:, n, 3], auto[n][:, 3], atol=1e-10, rtol=1e-10), n
    # lower orders are a prefix of higher ones, and order 0 is g(t)
    assert torch.equal(traj.derivatives(t, 2), analytic[:, :3])
    assert torch.equal(traj.derivatives(t, 0)[:, 0], traj.at(t))


def test_derivatives_match_finite_differences_in_float32():
    """The same in the default dtype, against central differences of the float64 goal."""
    traj32, traj64 = lissajous(dtype=torch.float32), lissajous()
    t, h = 1.234, 1e-4
    fd = (traj64.at(t + h) - traj64.at(t - h)) / (2 * h)
    assert torch.allclose(traj32.derivatives(t, 1)[:, 1].double(), fd, atol=1e-4)
    fd2 = (traj64.at(t + h) - 2 * traj64.at(t) + traj64.at(t - h)) / h**2
    assert torch.allclose(traj32.derivatives(t, 2)[:, 2].double(), fd2, atol=1e-3)


def test_scalar_and_per_episode_times():
    traj = lissajous(8)
    per_episode = torch.full((8,), 0.7, dtype=torch.float64)
    assert torch.equal(traj.at(0.7), traj.at(per_episode))
    times = torch.linspace(0, 3, 8, dtype=torch.float64)
    rows = torch.stack([traj.index([i]).at(float(times[i]))[0] for i in range(8)])
    assert torch.allclose(traj.at(times), rows, atol=1e-15)


def test_goal_is_a_sum_of_sinusoids():
    traj = lissajous(4)
    t = 2.5
    expected = traj.amplitude * torch.sin(traj.frequency * t + traj.phase) + traj.offset
    assert torch.allclose(traj.at(t), expected, atol=1e-15)


def test_window_holds_the_horizon_spaced_by_the_control_period():
    traj = lissajous(16)
    t = torch.linspace(0, 9.8, 16, dtype=torch.float64)
    window = traj.window(t)
    assert window.goals.shape == (16, HORIZON + 1, 4)
    assert window.horizon == HORIZON
    for k in range(HORIZON + 1):
        assert torch.allclose(window.goals[:, k], traj.at(t + k * CONTROL_DT), atol=1e-12), k
    assert torch.allclose(window.rate, traj.derivatives(t, 1)[:, 1], atol=1e-15)
    assert torch.equal(window.position, window.goals[:, 0, :3])
    assert torch.equal(window.yaw, window.goals[:, 0, 3])
    assert torch.equal(window.velocity, window.rate[:, :3])
    assert torch.equal(window.yaw_rate, window.rate[:, 3])
    short = traj.window(t, horizon=0)
    assert short.goals.shape == (16, 1, 4) and torch.equal(short.goals[:, 0], window.goals[:, 0])
    other = traj.window(t, horizon=3, dt=0.05)
    assert torch.allclose(other.goals[:, 3], traj.at(t + 0.15), atol=1e-12)


def test_hover_goal_is_constant():
    traj = make_episodes("hover", 0, range(32), dtype=torch.float64).trajectory
    d = traj.derivatives(3.0, 4)
    assert torch.equal(d[:, 0], traj.offset)
    assert torch.count_nonzero(d[:, 1:]) == 0
    window = traj.window(5.0)
    assert torch.equal(window.goals, traj.offset[:, None].expand(-1, HORIZON + 1, -1))


def test_task_ranges_are_those_of_the_spec():
    assert get_task("hover") is HOVER and get_task("lissajous") is LISSAJOUS
    assert HOVER.amplitude == ((0.0, 0.0), (0.0, 0.0))
    assert HOVER.frequency == ((-2.0, 2.0), (-2.0, 2.0))
    assert HOVER.offset == ((-2.0, 2.0), (-PI, PI))
    assert HOVER.init_position_offset == (-2.0, 2.0)
    assert HOVER.init_velocity_offset == (0.0, 0.0) and HOVER.init_angular_velocity == (0.0, 0.0)
    assert LISSAJOUS.amplitude == ((-2.0, 2.0), (-2.0, 2.0))
    assert LISSAJOUS.frequency == ((-3.0, 3.0), (-2.0, 2.0))
    assert LISSAJOUS.offset == ((-2.0, 2.0), (-PI, PI))
    assert LISSAJOUS.init_position_offset == (-0.5, 0.5)
    assert LISSAJOUS.init_velocity_offset == (-0.1, 0.1)
    assert LISSAJOUS.init_angular_velocity == (-0.1, 0.1)
    for task in (HOVER, LISSAJOUS):
        assert task.phase == (-PI, PI) and task.init_yaw == (-PI, PI)


def test_unknown_task_raises():
    with pytest.raises(ValueError, match="unknown task 'circle'"):
        get_task("circle")
