"""The batch-1 message maths of quad_sim.ros.conversions (plain floats, kept for speed) is pinned
to the batched core (quad_sim.state.point_state, quad_sim.rotation): COM and end-effector
odometry out, COM state back in from either, the reference message round trip."""

import math

import pytest
import torch

from quad_sim.names import BASE_FRAME, EE_FRAME, WORLD_FRAME
from quad_sim.ros.conversions import (
    com_arrays_from_odometry,
    odometry_pair,
    quaternion_yaw,
    reference_message,
    state_from_odometry,
    window_from_reference,
)
from quad_sim.rotation import quat_to_matrix, yaw_of
from quad_sim.state import make_state, point_state
from quad_sim.vehicles import AERIAL_MANIPULATOR

TOL = 1e-12


def random_state(seed):
    g = torch.Generator().manual_seed(seed)
    q = torch.randn(1, 4, generator=g, dtype=torch.float64)
    return make_state(
        torch.randn(1, 3, generator=g, dtype=torch.float64),
        torch.randn(1, 3, generator=g, dtype=torch.float64),
        q / q.norm(dim=1, keepdim=True),
        2 * torch.randn(1, 3, generator=g, dtype=torch.float64),
    )


def xyz(v):
    return [v.x, v.y, v.z]


@pytest.mark.parametrize("seed", range(5))
def test_odometry_pair_equals_point_state_of_com_and_end_effector(seed):
    state = random_state(seed)
    r = torch.tensor(AERIAL_MANIPULATOR.ee_offset, dtype=torch.float64)
    com_msg, ee_msg = odometry_pair(state, AERIAL_MANIPULATOR.ee_offset, 123_456_789)
    for msg, offset, frame in (
        (com_msg, torch.zeros(3, dtype=torch.float64), BASE_FRAME),
        (ee_msg, r, EE_FRAME),
    ):
        point = point_state(state, offset)
        rot = point.rotation_wb[0]
        assert msg.header.frame_id == WORLD_FRAME and msg.child_frame_id == frame
        assert msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 123_456_789
        assert xyz(msg.pose.pose.position) == pytest.approx(point.position_w[0].tolist(), abs=TOL)
        # REP-105: the twist is in the child (body-fixed) frame
        v_b = (rot.T @ point.velocity_w[0]).tolist()
        assert xyz(msg.twist.twist.linear) == pytest.approx(v_b, abs=TOL)
        assert xyz(msg.twist.twist.angular) == pytest.approx(state.omega_b[0].tolist(), abs=TOL)
        o = msg.pose.pose.orientation
        assert quaternion_yaw((o.x, o.y, o.z, o.w)) == pytest.approx(float(point.yaw[0]), abs=TOL)
        q = torch.tensor([[o.x, o.y, o.z, o.w]], dtype=torch.float64)
        assert torch.allclose(quat_to_matrix(q)[0], rot, atol=TOL)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("ee_input", [False, True])
def test_the_com_state_is_recovered_from_com_or_end_effector_odometry(seed, ee_input):
    state = random_state(seed)
    offset = AERIAL_MANIPULATOR.ee_offset
    com_msg, ee_msg = odometry_pair(state, offset, 0)
    back = state_from_odometry(ee_msg if ee_input else com_msg, offset if ee_input else None)
    for name in ("position_w", "velocity_w", "quaternion_wb", "omega_b"):
        assert torch.allclose(getattr(back, name), getattr(state, name), atol=TOL), name
    # reading the EE odometry as if it were the COM's is off by the arm: the offset matters
    p, *_ = com_arrays_from_odometry(ee_msg)
    assert math.dist(p, state.position_w[0].tolist()) == pytest.approx(
        math.hypot(*offset), rel=1e-9
    )


def test_reference_message_round_trip_unwraps_the_horizon_yaw():
    yaw = torch.linspace(3.0, 3.6, 11, dtype=torch.float64)  # crosses +pi
    goals = torch.stack(
        [
            torch.arange(11.0, dtype=torch.float64),
            torch.zeros(11),
            torch.ones(11, dtype=torch.float64),
            yaw,
        ],
        dim=1,
    )
    rate = [0.5, -0.25, 0.0, 0.3]
    msg = reference_message(goals.tolist(), rate, 5_000_000_000, 0.02)
    assert msg.points[3].time_from_start.nanosec == 60_000_000
    window = window_from_reference(msg, horizon=10)
    assert torch.allclose(window.goals[0], goals, atol=1e-12)
    assert window.rate[0].tolist() == pytest.approx(rate)
    with pytest.raises(ValueError, match="12 needed"):
        window_from_reference(msg, horizon=12)
    assert float(
        yaw_of(quat_to_matrix(torch.tensor([[0.0, 0.0, math.sin(1.5), math.cos(1.5)]]))[0:1])[0]
    ) == pytest.approx(3.0)


@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
def test_reused_messages_and_staging_equal_fresh_ones(dtype):
    """The nodes' reused messages (odometry_pair / reference_message / wrench_message with
    out=) equal fresh ones field by field (their CDR bytes differ only in the serializer's
    uninitialised alignment padding), and Batch1Inputs gives the State, window and time
    that state_from_odometry / window_from_reference give, as copies of its own."""
    from quad_sim.ros.conversions import Batch1Inputs, wrench_message

    offset = AERIAL_MANIPULATOR.ee_offset
    inputs = Batch1Inputs(10, dtype)
    reused = odometry_pair(random_state(0), offset, 5)
    ref_msg = reference_message([(0.0, 0.0, 0.0, 0.0)] * 11, (0.0,) * 4, 5, 0.02)
    wrench_msg = wrench_message(5, (1.0, 0.0, 0.0, 0.0))
    for seed in (1, 2):
        state, stamp = random_state(seed), 10**9 + seed * 20_000_000
        fresh = odometry_pair(state, offset, stamp)
        again = odometry_pair(state, offset, stamp, reused)
        assert again[0] is reused[0] and again[0] == fresh[0] and again[1] == fresh[1]
        g = torch.Generator().manual_seed(seed)
        goals = torch.randn(11, 4, generator=g, dtype=torch.float64).tolist()
        rate = torch.randn(4, generator=g, dtype=torch.float64).tolist()
        out = reference_message(goals, rate, stamp, 0.02, EE_FRAME, ref_msg)
        assert out is ref_msg
        assert out == reference_message(goals, rate, stamp, 0.02, EE_FRAME)
        command = torch.randn(4, generator=g, dtype=torch.float64).tolist()
        assert wrench_message(stamp, command, wrench_msg) == wrench_message(stamp, command)
        got = inputs.state(fresh[1], offset)
        want = state_from_odometry(fresh[1], offset, dtype)
        for name in (
            "position_w",
            "velocity_w",
            "quaternion_wb",
            "omega_b",
            "rotor_speed",
            "failed",
        ):
            assert torch.equal(getattr(got, name), getattr(want, name)), name
        window, expected = inputs.window(out), window_from_reference(out, 10, dtype)
        assert torch.equal(window.goals, expected.goals)
        assert torch.equal(window.rate, expected.rate)
        assert float(inputs.time(0.5 * seed)) == 0.5 * seed
        kept = got.position_w.clone()
        inputs.state(odometry_pair(random_state(9), offset, stamp)[0])
        assert torch.equal(got.position_w, kept)  # a kept input is not overwritten
