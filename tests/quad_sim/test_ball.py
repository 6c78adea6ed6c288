"""Ball catching: ballistics against the closed form, the throws, the goal sequence, catch rule."""

import math

import numpy as np
import pytest
import torch

from quad_sim.ball import (
    GRAVITY,
    TIMES_TO_CATCH,
    BallConfig,
    GoalSequence,
    catch_test,
    crossing_time,
    make_throws,
    vertical_speed,
)


def test_spec_example_vz_6_5_crosses_after_1_53_s():
    # 0.5 = 2 + 6.5 t - 4.905 t^2  ->  t = (6.5 + sqrt(6.5^2 + 2 g 1.5)) / g = 1.5256 s
    t = crossing_time(6.5)
    assert t == pytest.approx((6.5 + math.sqrt(6.5**2 + 2 * 9.81 * 1.5)) / 9.81, rel=1e-12)
    assert abs(t - 1.53) < 0.005
    assert vertical_speed(1.53) == pytest.approx(6.524, abs=1e-3)


@pytest.mark.parametrize("T", TIMES_TO_CATCH)
def test_vertical_speed_and_crossing_time_invert_and_match_a_fine_integration(T):
    vz = vertical_speed(T)
    assert crossing_time(vz) == pytest.approx(T, abs=1e-12)
    # semi-implicit integration at 1e-5 s: the ball reaches 0.5 m going down at T
    dt, z, v, t = 1e-5, 2.0, vz, 0.0
    while not (z <= 0.5 and v < 0):
        v -= GRAVITY * dt
        z += v * dt
        t += dt
    assert t == pytest.approx(T, abs=2e-4)


def test_throws_cross_the_catch_height_at_the_crossing_point():
    cfg = BallConfig(time_to_catch=1.09)
    th = make_throws(cfg, 0, range(6))
    assert np.all(np.abs(th.velocity_w[..., :2]) <= 1.0)
    for j, t_c in enumerate(th.crossing_time):
        pos, vel, k = th.ball_at(t_c)
        assert k == j
        np.testing.assert_allclose(pos, th.crossing_w[:, j], atol=1e-12)
        assert np.all(vel[:, 2] < 0)  # caught on the way down
        np.testing.assert_allclose(th.crossing_w[:, j, 2], 0.5)
    # by default (the authors' geometry) every throw leaves from 2 m above the start point
    np.testing.assert_allclose(th.launch_w[..., :2], 0.0)
    np.testing.assert_allclose(th.launch_w[..., 2], 2.0)
    # horizontal displacement of a throw = v_h T
    np.testing.assert_allclose(
        th.crossing_w[:, :, :2] - th.launch_w[:, :, :2], th.velocity_w[:, :, :2] * 1.09, atol=1e-12
    )


def test_chained_throws_leave_from_the_previous_crossing_point():
    """The former geometry, kept as an option: throw j > 0 leaves from above the crossing point
    of throw j - 1; the throws' velocities are the same as the default geometry's."""
    chained = make_throws(BallConfig(time_to_catch=1.09, throw_origin="previous"), 0, range(6))
    default = make_throws(BallConfig(time_to_catch=1.09), 0, range(6))
    np.testing.assert_allclose(chained.launch_w[:, 0, :2], 0.0)
    np.testing.assert_allclose(chained.launch_w[:, 1:, :2], chained.crossing_w[:, :-1, :2])
    np.testing.assert_allclose(
        chained.crossing_w[:, :, :2] - chained.launch_w[:, :, :2],
        chained.velocity_w[:, :, :2] * 1.09,
        atol=1e-12,
    )
    np.testing.assert_array_equal(chained.velocity_w, default.velocity_w)
    assert not np.allclose(chained.crossing_w[:, 1:], default.crossing_w[:, 1:])
    with pytest.raises(ValueError, match="throw_origin"):
        BallConfig(throw_origin="above")


def test_throws_are_bit_identical_alone_or_batched_and_paired_across_times_to_catch():
    a = make_throws(BallConfig(time_to_catch=0.79), 3, range(50))
    b = make_throws(BallConfig(time_to_catch=0.79), 3, [17])
    assert np.array_equal(a.velocity_w[17], b.velocity_w[0])
    c = make_throws(BallConfig(time_to_catch=1.99), 3, range(50))
    assert np.array_equal(a.velocity_w[..., :2], c.velocity_w[..., :2])
    d = make_throws(BallConfig(time_to_catch=0.79), 4, range(50))
    assert not np.array_equal(a.velocity_w, d.velocity_w)
    # uniform over [-1, 1]: mean near 0, spread near 1/sqrt(3)
    v = make_throws(BallConfig(), 0, range(2000)).velocity_w[..., :2]
    assert abs(v.mean()) < 0.03 and abs(v.std() - 1 / math.sqrt(3)) < 0.02


def test_bad_ball_config_is_refused_naming_the_field():
    with pytest.raises(ValueError, match="time_to_catch"):
        BallConfig(time_to_catch=2.5)
    with pytest.raises(ValueError, match="throw_height"):
        BallConfig(throw_height=0.2)


def test_goal_sequence_switches_at_the_throws_and_hides_the_next_goal():
    th = make_throws(BallConfig(), 0, range(3))
    goals = GoalSequence.from_throws(th, dtype=torch.float64)
    crossing = torch.as_tensor(th.crossing_w)
    torch.testing.assert_close(goals.at(0.0)[:, :3], crossing[:, 0])
    torch.testing.assert_close(goals.at(1.99)[:, :3], crossing[:, 0])
    torch.testing.assert_close(goals.at(2.0)[:, :3], crossing[:, 1])
    torch.testing.assert_close(goals.at(9.99)[:, :3], crossing[:, 4])
    w = goals.window(torch.full((3,), 1.9, dtype=torch.float64), 10, 0.02)
    assert w.goals.shape == (3, 11, 4)
    torch.testing.assert_close(w.goals[:, -1], goals.at(1.9))  # not the goal of t = 2.1
    assert torch.all(w.rate == 0) and torch.all(goals.derivatives(1.0, 2)[:, 1:] == 0)


def _line_through(th, j, miss_m, times):
    """EE x, y moving at 1 m/s along x, passing the crossing point of throw j at its crossing
    time, offset by miss_m along y."""
    tc = th.crossing_time[j]
    xy = np.zeros((1, len(times), 2))
    xy[0, :, 0] = th.crossing_w[0, j, 0] + (times - tc)
    xy[0, :, 1] = th.crossing_w[0, j, 1] + miss_m
    return xy


@pytest.mark.parametrize("miss, caught", [(0.0, True), (0.039, True), (0.041, False)])
def test_catch_is_within_4_cm_horizontally_at_the_crossing(miss, caught):
    th = make_throws(BallConfig(time_to_catch=0.79), 0, [0])  # crossing at 0.79 s: between
    times = np.arange(0, 501) * 0.02  # the samples 0.78 and 0.80
    got = catch_test(times, _line_through(th, 0, miss, times), th)
    assert got[0, 0] == caught
    assert not got[0, 1:].any()  # the other balls cross elsewhere


def test_catch_interpolates_between_samples_and_a_nan_misses():
    th = make_throws(BallConfig(time_to_catch=0.79), 0, [0])
    times = np.arange(0, 501) * 0.02
    xy = _line_through(th, 0, 0.0, times)
    # 3.9 cm off the line at 1 m/s: the nearest samples (0.01 s away) are 4.03 cm from the
    # crossing point, so only the interpolated position (3.9 cm) is a catch
    xy[..., 1] += 0.039
    near = np.hypot(0.039, 0.01)
    assert near > 0.04 and catch_test(times, xy, th)[0, 0]
    xy[0, 39:41] = np.nan
    assert not catch_test(times, xy, th)[0, 0]


def test_ball_task_names_round_trip_and_bad_ones_are_refused():
    from quad_sim.ball import parse_task, task_episodes, task_name

    assert task_name(1.53) == "ball-1.53" and parse_task("ball-1.53").time_to_catch == 1.53
    assert parse_task("ball-1.53").throw_origin == "start"
    assert task_name(1.09, "previous") == "ball-1.09-chained"
    chained = parse_task("ball-1.09-chained")
    assert (chained.time_to_catch, chained.throw_origin) == (1.09, "previous")
    assert task_episodes("ball-1.09-chained", 0, [0]).task == "ball-1.09-chained"
    assert parse_task("lissajous") is None
    with pytest.raises(ValueError, match="ball-x"):
        parse_task("ball-x")
    with pytest.raises(ValueError, match="ball-2.5.*time_to_catch"):
        parse_task("ball-2.5")
    ep = task_episodes("ball-0.79", 0, [3, 4], dtype=torch.float64)
    th = make_throws(BallConfig(time_to_catch=0.79), 0, [3, 4])
    # the end-effector starts at rest at the start point, heading 0, goal = first crossing
    torch.testing.assert_close(
        ep.trajectory.at(0.0)[:, :3] + ep.position_offset,
        torch.tensor([[0.0, 0.0, 0.5]] * 2, dtype=torch.float64),
    )
    torch.testing.assert_close(ep.trajectory.at(0.0)[:, :3], torch.as_tensor(th.crossing_w[:, 0]))
    assert torch.all(ep.velocity_offset == 0) and torch.all(ep.dr_unit == 0)
