"""Hand-checked RL observations and action scaling."""

import math

import pytest
import torch

from quad_rl.action import ActionScaling
from quad_rl.observation import ObservationLayout, build_observation, com_reference
from quad_sim.control_interface import observe
from quad_sim.rotation import yaw_to_quat
from quad_sim.state import make_state
from quad_sim.tasks import ReferenceWindow
from quad_sim.vehicles import AERIAL_MANIPULATOR, GRAVITY, QUADROTOR

D = torch.float64


def _state(p, v, yaw, omega_b):
    return make_state(
        torch.tensor([p], dtype=D),
        torch.tensor([v], dtype=D),
        yaw_to_quat(torch.tensor([yaw], dtype=D)),
        torch.tensor([omega_b], dtype=D),
    )


def _window(goals, rate):
    return ReferenceWindow(torch.tensor([goals], dtype=D), torch.tensor([rate], dtype=D))


def test_layout_names_and_sizes():
    ff, none = ObservationLayout("ff", "ee"), ObservationLayout("none", "com")
    assert ff.size == 61 and none.size == 21
    assert [n for n, _ in ff.fields] == [
        "position_error_b",
        "attitude_error",
        "gravity_b",
        "velocity_error_b",
        "omega_error_b",
        "horizon",
    ]
    assert ff.slices["attitude_error"] == slice(3, 12) and ff.slices["horizon"] == slice(21, 61)
    assert ObservationLayout.from_dict(ff.to_dict()) == ff
    bad = ff.to_dict()
    bad["fields"][0][2] = 4
    with pytest.raises(ValueError, match="layout"):
        ObservationLayout.from_dict(bad)
    with pytest.raises(ValueError, match="mode"):
        ObservationLayout("pid", "ee")


def test_known_state_and_reference_quadrotor():
    # vehicle at (1, 2, 3), heading +y (yaw 90 deg), level; flying +x at 1 m/s
    state = _state([1.0, 2.0, 3.0], [1.0, 0.0, 0.0], math.pi / 2, [0.1, 0.2, 0.3])
    goals = [[0.1 * k, 2.0, 3.0, 0.1 * k] for k in range(11)]  # goal k: x = 0.1 k, yaw = 0.1 k
    window = _window(goals, [0.0, 0.0, 0.0, 0.5])  # v_d = 0, yaw rate 0.5
    layout = ObservationLayout("ff", "ee")
    obs = build_observation(
        observe(state, torch.zeros(3, dtype=D), window, torch.zeros(1, dtype=D)),
        layout,
        torch.zeros(3, dtype=D),
    )
    parts = layout.split(obs)
    tol = dict(atol=1e-12, rtol=0)
    # R_BW = R_z(-90 deg): world +x is body -y (to the right of a vehicle facing +y)
    torch.testing.assert_close(
        parts["position_error_b"], torch.tensor([[0.0, -1.0, 0.0]], dtype=D), **tol
    )
    # R_WB^T R_d = R_z(-90) R_z(0), row-major
    torch.testing.assert_close(
        parts["attitude_error"],
        torch.tensor([[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0]], dtype=D),
        **tol,
    )
    torch.testing.assert_close(parts["gravity_b"], torch.tensor([[0.0, 0.0, -1.0]], dtype=D), **tol)
    torch.testing.assert_close(
        parts["velocity_error_b"], torch.tensor([[0.0, -1.0, 0.0]], dtype=D), **tol
    )
    # omega_b - R_BW (0, 0, 0.5)
    torch.testing.assert_close(
        parts["omega_error_b"], torch.tensor([[0.1, 0.2, -0.2]], dtype=D), **tol
    )
    horizon = parts["horizon"].view(10, 4)
    for k in range(1, 11):
        # p_d,k - p = (0.1 k - 1, 0, 0) world -> body (0, 1 - 0.1 k, 0); yaw 0.1 k - pi/2
        torch.testing.assert_close(
            horizon[k - 1],
            torch.tensor([0.0, 1.0 - 0.1 * k, 0.0, 0.1 * k - math.pi / 2], dtype=D),
            **tol,
        )


def test_horizon_yaw_difference_is_wrapped_and_none_mode_drops_it():
    state = _state([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], -3.0, [0.0, 0.0, 0.0])
    window = _window([[0.0, 0.0, 0.0, 3.0]] * 11, [0.0] * 4)
    ob = observe(state, torch.zeros(3, dtype=D), window, torch.zeros(1, dtype=D))
    ff = build_observation(ob, ObservationLayout("ff", "ee"), torch.zeros(3, dtype=D))
    torch.testing.assert_close(ff[0, 24::4], torch.full((10,), 6.0 - 2 * math.pi, dtype=D))
    none = build_observation(ob, ObservationLayout("none", "ee"), torch.zeros(3, dtype=D))
    assert none.shape == (1, 21)
    torch.testing.assert_close(none, ff[:, :21])


def test_manipulator_ee_and_com_observers_agree_at_the_goal():
    # EE exactly on its goal with the goal yaw: both observers see zero position/velocity error
    offset = torch.tensor(AERIAL_MANIPULATOR.ee_offset, dtype=D)
    yaw, yaw_rate = math.pi / 2, 1.0
    ee_goal = torch.tensor([1.0, 1.0, 1.0], dtype=D)
    arm_w = torch.tensor([-0.16, 0.0, 0.0], dtype=D)  # R_z(90 deg) (0, 0.16, 0)
    com = (ee_goal - arm_w).tolist()
    v_ee = [0.0, -0.16, 0.0]  # omega x arm = (0, 0, 1) x (-0.16, 0, 0)
    state = _state(com, [0.0, 0.0, 0.0], yaw, [0.0, 0.0, yaw_rate])
    window = _window([[*ee_goal.tolist(), yaw]] * 11, [*v_ee, yaw_rate])
    ob = observe(state, offset, window, torch.zeros(1, dtype=D))
    for point in ("ee", "com"):
        layout = ObservationLayout("none", point)
        parts = layout.split(build_observation(ob, layout, offset))
        for name in ("position_error_b", "velocity_error_b", "omega_error_b"):
            torch.testing.assert_close(parts[name], torch.zeros(1, 3, dtype=D), atol=1e-12, rtol=0)
    ref = com_reference(window, offset)
    torch.testing.assert_close(ref.position, torch.tensor([com], dtype=D), atol=1e-12, rtol=0)
    torch.testing.assert_close(ref.velocity, torch.zeros(1, 3, dtype=D), atol=1e-12, rtol=0)


def test_action_scaling_hits_the_limits_exactly():
    s = ActionScaling.for_vehicle(QUADROTOR)
    t_max = 3.0 * 0.8 * GRAVITY
    a = torch.tensor(
        [
            [1.0, 1.0, 1.0, 1.0],
            [-1.0, -1.0, -1.0, -1.0],
            [7.0, -9.0, 3.0, -2.0],
            [2.0 / 3.0 - 1.0, 0.0, 0.0, 0.0],
        ],
        dtype=D,
    )
    w = s.to_wrench(a)
    assert w[0].tolist() == [t_max, 0.5, 0.5, 0.025]
    assert w[1].tolist() == [0.0, -0.5, -0.5, -0.025]
    assert w[2].tolist() == [t_max, -0.5, 0.5, -0.025]  # clipped to [-1, 1] first
    assert w[3, 0].item() == pytest.approx(0.8 * GRAVITY)  # a0 = 2 / (T/W) - 1 hovers
    torch.testing.assert_close(s.to_action(w[:2]), a[:2])
    assert torch.isnan(s.to_wrench(torch.full((1, 4), float("nan"), dtype=D))).all()
