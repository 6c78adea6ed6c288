"""The objective kernels (quad_eval.objective) against the eager-torch oracle
(tests/oracle/objective_torch.py) on random points, wrapped yaws and non-finite values."""

import math

import pytest
import torch

from quad_eval import objective
from quad_sim.rotation import rot_z
from quad_sim.state import PointState
from quad_sim.tasks import ReferenceWindow
from tests.oracle import objective_torch as oracle
from tests.oracle.compare import relative_error


def _batch(n, dtype, seed=0):
    g = torch.Generator().manual_seed(seed)

    def rnd(*shape, s=1.0):
        return (s * torch.randn(*shape, generator=g, dtype=torch.float64)).to(dtype)

    yaw = rnd(n, s=10.0)  # many turns: exercises the wrap
    point = PointState(rnd(n, 3, s=4.0), rnd(n, 3), yaw, rnd(n, 3), rot_z(yaw))
    window = ReferenceWindow(rnd(n, 11, 4, s=4.0), rnd(n, 4))
    return point, window


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-14), (torch.float32, 1e-6)])
def test_errors_reward_and_divergence_match_the_oracle(dtype, tol):
    point, window = _batch(257, dtype)
    point.position_w[5, 1] = float("nan")
    point.velocity_w[9, 0] = float("inf")
    got, ref = objective.tracking_errors(point, window), oracle.tracking_errors(point, window)
    for name in ("position", "yaw", "velocity", "omega"):
        a, b = getattr(got, name), getattr(ref, name)
        finite = torch.isfinite(b)
        assert torch.equal(torch.isfinite(a), finite), name
        assert relative_error(a[finite], b[finite]) <= tol, name
    assert torch.equal(objective.diverged(got), oracle.diverged(ref))
    for kernel in ("squared", "linear"):
        for delta_p in (0.1, 0.8):
            cfg = objective.ObjectiveConfig(delta_p=delta_p, kernel=kernel)
            a, b = objective.reward_rate(got, cfg), oracle.reward_rate(ref, cfg)
            finite = torch.isfinite(b)
            assert torch.equal(torch.isfinite(a), finite)
            assert relative_error(a[finite], b[finite]) <= tol
            assert a.dtype == dtype


def test_wrap_is_that_of_torch_remainder_at_the_branch_cut():
    yaw = torch.tensor([math.pi, -math.pi, 3 * math.pi, 0.0, 1e-12, -7.0], dtype=torch.float64)
    point = PointState(
        torch.zeros(6, 3, dtype=torch.float64),
        torch.zeros(6, 3, dtype=torch.float64),
        yaw,
        torch.zeros(6, 3, dtype=torch.float64),
        rot_z(yaw),
    )
    window = ReferenceWindow(
        torch.zeros(6, 1, 4, dtype=torch.float64), torch.zeros(6, 4, dtype=torch.float64)
    )
    assert torch.equal(
        objective.tracking_errors(point, window).yaw, oracle.tracking_errors(point, window).yaw
    )


def test_the_reward_terms_are_the_formula_and_sum_to_the_reward_exactly():
    point, window = _batch(64, torch.float64, seed=3)
    errors = objective.tracking_errors(point, window)
    for delta_p in (0.1, 0.8):
        cfg = objective.ObjectiveConfig(delta_p=delta_p)
        terms = objective.reward_terms(errors, cfg)
        e2 = (errors.position**2).sum(1)
        expected = torch.stack(
            (
                15 * torch.exp(-e2 / delta_p),
                -4 * errors.yaw.abs(),
                -0.05 * errors.velocity.norm(dim=1),
                -0.01 * errors.omega.norm(dim=1),
            ),
            1,
        )
        assert relative_error(terms, expected) <= 1e-14
        total = ((terms[:, 0] + terms[:, 1]) + terms[:, 2]) + terms[:, 3]
        assert torch.equal(total, objective.reward_rate(errors, cfg))
    assert objective.REWARD_TERMS == ("tracking", "yaw", "velocity", "rate")
