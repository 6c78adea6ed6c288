"""Horizon-estimated reference derivatives against the analytic ones (stated tolerances)."""

import math

import pytest
import torch

from quad_gc.reference_derivatives import (
    FIT_DEGREE,
    fit_weights,
    reference_from_trajectory,
    reference_from_window,
)
from quad_sim.episodes import make_episodes
from quad_sim.rotation import wrap_angle
from quad_sim.tasks import ReferenceWindow
from quad_sim.vehicles import AERIAL_MANIPULATOR

# Max |error| over 1000 SPEC Lissajous references at random times (A <= 2 m, w <= 3 rad/s:
# |a| <= 18 m/s^2, |jerk| <= 54 m/s^3, |snap| <= 162 m/s^4), degree-5 fit of the 11 samples.
TOLERANCE = {  # dtype: (acceleration, jerk, snap, yaw acceleration)
    torch.float64: (2e-3, 0.2, 6.0, 2e-4),
    torch.float32: (2e-2, 1.0, 20.0, 2e-2),
}


def _window_and_truth(dtype, ee=None, n=1000):
    traj = make_episodes("lissajous", 0, range(n), purpose="tune", dtype=dtype).trajectory
    gen = torch.Generator().manual_seed(1)
    t = (torch.rand(n, generator=gen, dtype=torch.float64) * 10).to(dtype)
    return traj.window(t), reference_from_trajectory(traj, t, ee)


@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
def test_horizon_fit_matches_analytic_derivatives(dtype):
    assert FIT_DEGREE == 5
    window, truth = _window_and_truth(dtype)
    est = reference_from_window(window, "ff")
    tol = TOLERANCE[dtype]
    for name, bound in zip(("acceleration", "jerk", "snap"), tol[:3], strict=True):
        err = (getattr(est, name) - getattr(truth, name)).abs().max()
        assert err < bound, (name, float(err))
    assert (est.yaw_acc - truth.yaw_acc).abs().max() < tol[3]
    assert torch.equal(est.position, truth.position.to(dtype)) or torch.allclose(
        est.position, truth.position, atol=1e-5
    )
    assert torch.allclose(est.velocity, truth.velocity, atol=1e-5)


def test_manipulator_com_reference_from_horizon_matches_the_analytic_chain_rule():
    ee = torch.tensor(AERIAL_MANIPULATOR.ee_offset, dtype=torch.float64)
    window, truth = _window_and_truth(torch.float64, ee)
    est = reference_from_window(window, "ff", ee)
    assert torch.allclose(est.position, truth.position, atol=1e-12)
    assert torch.allclose(est.velocity, truth.velocity, atol=1e-12)
    # the COM path adds the yaw-rotated arm (|r| psi'^4 ... terms): looser than the EE bounds
    assert (est.acceleration - truth.acceleration).abs().max() < 5e-3
    assert (est.jerk - truth.jerk).abs().max() < 0.5
    assert (est.snap - truth.snap).abs().max() < 20.0
    # p_com = p_ee - Rz(psi) r: |p_ee - p_com| = |r| exactly
    dist = (window.position - est.position).norm(dim=1)
    assert torch.allclose(dist, torch.full_like(dist, 0.16), atol=1e-12)


def test_wrapped_horizon_yaw_gives_the_same_derivatives():
    window, _ = _window_and_truth(torch.float64, n=200)
    goals = window.goals.clone()
    goals[..., 3] = wrap_angle(goals[..., 3] + 3.0)  # wrapped (as from a ROS quaternion)
    a = reference_from_window(window, "ff")
    b = reference_from_window(ReferenceWindow(goals, window.rate), "ff")
    assert torch.allclose(a.yaw_acc, b.yaw_acc, atol=1e-6)
    assert torch.allclose(wrap_angle(b.yaw - a.yaw - 3.0), torch.zeros_like(a.yaw), atol=1e-9)


@pytest.mark.parametrize("mode", ["none", "pid"])
def test_none_and_pid_see_only_g_and_its_rate(mode):
    window, truth = _window_and_truth(torch.float64, n=50)
    est = reference_from_window(window, mode)
    assert torch.allclose(est.position, truth.position)
    assert torch.allclose(est.velocity, truth.velocity)
    for name in ("acceleration", "jerk", "snap", "yaw_acc"):
        assert not getattr(est, name).any()
    # the horizon is not read: garbage in it changes nothing
    goals = window.goals.clone()
    goals[:, 1:] = math.nan
    est2 = reference_from_window(ReferenceWindow(goals, window.rate), mode)
    assert torch.equal(est.position, est2.position) and not est2.acceleration.isnan().any()


def test_fit_weights_are_exact_for_polynomials_up_to_the_degree():
    w = fit_weights(dtype=torch.float64)
    tau = torch.arange(1, 11, dtype=torch.float64) * 0.02
    y = 0.5 * 3.0 * tau**2 + 2.0 * tau**3 - 1.5 * tau**4 + 0.7 * tau**5  # y(0) = y'(0) = 0
    d = w @ y
    assert torch.allclose(d, torch.tensor([3.0, 12.0, -36.0], dtype=torch.float64), atol=1e-8)
    with pytest.raises(ValueError, match="fit degree"):
        fit_weights(degree=3)
