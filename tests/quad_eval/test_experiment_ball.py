"""Offline ball catching: one batched rollout for every time-to-catch, identical alone or in a
batch, and a controller that never moves catches only the balls that land on it."""

import numpy as np
import pytest
import torch

from quad_eval.controllers import build_controller
from quad_eval.experiments.ball import evaluate_ball
from quad_sim.ball import BallConfig, make_throws
from quad_sim.vehicles import load_vehicle


def test_batched_evaluations_equal_alone_float64():
    v = load_vehicle("aerial_manipulator")
    ctrl = build_controller("gc", "GC-Man", v, dtype=torch.float64)
    many = evaluate_ball(ctrl, v, [0.79, 1.99], 3, dtype=torch.float64, distances=True)
    one = evaluate_ball(ctrl, v, [1.99], 1, dtype=torch.float64, distances=True)
    assert many[0.79].shape == (3, 5)
    np.testing.assert_allclose(many[1.99][:1], one[1.99], rtol=1e-12, atol=1e-12)
    assert np.isfinite(many[0.79]).all()


class Frozen:
    """Holds the end-effector where it starts: hover thrust, no moments."""

    def __init__(self, vehicle):
        self.w = torch.tensor([[vehicle.mass * 9.81, 0.0, 0.0, 0.0]], dtype=torch.float64)

    def reset(self, mask):
        pass

    def act(self, obs):
        return self.w.expand(obs.time.shape[0], 4)


def test_a_vehicle_that_stays_put_misses_by_the_throw_displacement():
    v = load_vehicle("aerial_manipulator")
    d = evaluate_ball(Frozen(v), v, [1.09], 4, dtype=torch.float64, distances=True)[1.09]
    th = make_throws(BallConfig(time_to_catch=1.09), 0, range(4))
    # the EE stays at the start (0, 0): the miss is the crossing point's horizontal distance
    np.testing.assert_allclose(d, np.linalg.norm(th.crossing_w[..., :2], axis=2), atol=1e-9)


def test_a_vehicle_that_stays_put_under_chained_throws_misses_by_their_crossing_points():
    """The former geometry: each ball leaves from above the previous crossing point, so a
    vehicle that does not move misses by the running sum of the throws' displacements."""
    v = load_vehicle("aerial_manipulator")
    d = evaluate_ball(
        Frozen(v), v, [1.09], 4, dtype=torch.float64, distances=True, throw_origin="previous"
    )[1.09]
    th = make_throws(BallConfig(time_to_catch=1.09, throw_origin="previous"), 0, range(4))
    np.testing.assert_allclose(d, np.linalg.norm(th.crossing_w[..., :2], axis=2), atol=1e-9)
    summed = np.cumsum(th.velocity_w[..., :2] * 1.09, axis=1)
    np.testing.assert_allclose(th.crossing_w[..., :2], summed, atol=1e-12)


def test_the_approach_of_a_known_path_gives_its_crossing_and_overshoot():
    """A synthetic end-effector that, after each throw, flies to 110 % of the way to the
    crossing point by 0.5 s, then back to it by 1 s: e crosses zero at 0.5 / 1.1 s and
    overshoots by 10 % of the throw distance."""
    from quad_eval.experiments.ball import along_track, approach_summary

    th = make_throws(BallConfig(time_to_catch=1.53), 0, range(20))
    times = np.arange(501) * 0.02
    ee = np.zeros((20, 501, 2))
    here = np.zeros((20, 2))
    for j, t0 in enumerate(th.throw_time):
        goal = th.crossing_w[:, j, :2]
        for i in range(int(round(t0 / 0.02)), 501):
            tau = times[i] - t0
            s = 1.1 * min(tau / 0.5, 1.0) - 0.1 * min(max(tau - 0.5, 0.0) / 0.5, 1.0)
            ee[:, i] = here + s * (goal - here)
        here = goal
    tau, e, dist = along_track(times, ee, th)
    assert e.shape == (100, 101) and np.allclose(e[:, 0], 1.0)
    s = approach_summary(tau, e, dist)
    assert s["first_zero_crossing_s"] == 0.46  # the first sample past 0.4545 s
    assert s["peak_overshoot"] == pytest.approx(0.10, abs=1e-9)
    assert s["never_crossing"] == 0
