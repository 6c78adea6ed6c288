"""Offline ball catching: one batched rollout for every time-to-catch, identical alone or in a
batch, and a controller that never moves catches only the balls that land on it."""

import numpy as np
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
    d = evaluate_ball(Frozen(v), v, [1.09], 4, dtype=torch.float64, distances=True,
                      throw_origin="previous")[1.09]
    th = make_throws(BallConfig(time_to_catch=1.09, throw_origin="previous"), 0, range(4))
    np.testing.assert_allclose(d, np.linalg.norm(th.crossing_w[..., :2], axis=2), atol=1e-9)
    summed = np.cumsum(th.velocity_w[..., :2] * 1.09, axis=1)
    np.testing.assert_allclose(th.crossing_w[..., :2], summed, atol=1e-12)
