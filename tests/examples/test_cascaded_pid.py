"""examples.cascaded_pid: the cascaded PID (Euler-angle attitude P-loop) behind the shared
Controller interface: it holds a hover exactly, converges from a step, tracks a Lissajous
reference with its horizon feedforward, on both vehicles, float32 and float64, and builds
through quad_sim.controller_factory."""

import dataclasses
import math

import pytest
import torch

from examples.cascaded_pid import GAINS, acceleration_weights, euler_zyx, make_controller
from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.controller_factory import FactoryError, build_factory_controller
from quad_sim.episodes import make_episodes
from quad_sim.rotation import quat_to_matrix
from quad_sim.vehicles import load_vehicle

SPEC = "examples.cascaded_pid:make_controller"
DEVICES = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])


def errors(vehicle, task, offset, dtype, device="cpu", steps=500, n=6, **gains):
    """(N, steps, 2) |position error| (m) and |yaw error| (rad), started at the reference
    (heading, zero velocity and rates) plus a position OFFSET (m)."""
    v = load_vehicle(vehicle)
    eps = make_episodes(task, 0, range(n), purpose="eval", dtype=dtype, device=device)
    zero = torch.zeros_like(eps.position_offset)
    eps = dataclasses.replace(
        eps,
        position_offset=zero + torch.tensor(offset, dtype=dtype, device=device),
        velocity_offset=zero,
        yaw=eps.trajectory.at(0.0)[:, 3],
        omega_b=zero,
    )
    ctl = build_factory_controller(SPEC, v, dtype, device=device, params=gains)
    with torch.inference_mode():
        result = rollout(ctl, eps, RolloutConfig(vehicle=v, steps=steps, keep_history=True))
    return result.metrics.error_history.cpu()


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("dtype, tol", [(torch.float64, 1e-9), (torch.float32, 1e-4)])
@pytest.mark.parametrize("vehicle", ["quadrotor", "aerial_manipulator"])
def test_zero_error_hover_stays_at_zero(vehicle, dtype, tol, device):
    h = errors(vehicle, "hover", [0.0, 0.0, 0.0], dtype, device, steps=250)
    assert h[..., 0].max() < tol and h[..., 1].max() < tol


@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
@pytest.mark.parametrize("vehicle", ["quadrotor", "aerial_manipulator"])
def test_converges_from_an_offset_step(vehicle, dtype):
    """A 0.71 m step (0.5, -0.3, 0.4): within 0.1 m after 1 s, 0.03 m after 3 s and 0.02 m
    after 10 s (the integral's slow tail); never more than 1 cm beyond the start (the
    manipulator's end-effector first swings away as the body tilts: 6 mm)."""
    h = errors(vehicle, "hover", [0.5, -0.3, 0.4], dtype)[..., 0]
    start = math.sqrt(0.5**2 + 0.3**2 + 0.4**2)
    torch.testing.assert_close(
        h[:, 0].double(), torch.full((6,), start, dtype=torch.float64), atol=0.02, rtol=0
    )  # the first recorded step has moved
    assert h.max() <= start + 0.01
    assert h[:, 50].max() < 0.1 and h[:, 150:].max() < 0.03 and h[:, -1].max() < 0.02


def test_tracks_a_lissajous_from_a_perfect_start_with_the_horizon_feedforward():
    with_ff = errors("quadrotor", "lissajous", [0.0, 0.0, 0.0], torch.float64, n=16)[..., 0]
    without = errors("quadrotor", "lissajous", [0.0, 0.0, 0.0], torch.float64, n=16, ff=0.0)[..., 0]
    assert with_ff.mean() < 0.1  # measured 0.077 m
    assert without.mean() > 3 * with_ff.mean()  # the horizon is what makes it track
    none = errors("quadrotor", "lissajous", [0.0, 0.0, 0.0], torch.float64, n=16, mode="none")[
        ..., 0
    ]
    torch.testing.assert_close(none, without)  # mode 'none': no horizon feedforward


def test_acceleration_weights_differentiate_a_quadratic_exactly():
    dt, h = 0.02, 10
    t = torch.arange(h + 1, dtype=torch.float64) * dt
    w = acceleration_weights(h, dt)
    torch.testing.assert_close(
        (w * (1.0 + 2.0 * t + 0.5 * 3.7 * t**2)).sum(), torch.tensor(3.7, dtype=torch.float64)
    )
    torch.testing.assert_close(w.sum(), torch.tensor(0.0, dtype=torch.float64), atol=1e-9, rtol=0)


def test_euler_angles_of_a_known_rotation():
    roll, pitch, yaw = 0.3, -0.2, 2.5

    def rx(a):
        return torch.tensor(
            [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]],
            dtype=torch.float64,
        )

    def ry(a):
        return torch.tensor(
            [[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]],
            dtype=torch.float64,
        )

    def rz(a):
        return torch.tensor(
            [[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]],
            dtype=torch.float64,
        )

    rot = (rz(yaw) @ ry(pitch) @ rx(roll))[None]
    torch.testing.assert_close(
        euler_zyx(rot)[0], torch.tensor([roll, pitch, yaw], dtype=torch.float64)
    )
    q = torch.tensor([[0.0, 0.0, math.sin(0.5), math.cos(0.5)]], dtype=torch.float64)
    torch.testing.assert_close(
        euler_zyx(quat_to_matrix(q))[0, 2], torch.tensor(1.0, dtype=torch.float64)
    )


def test_reset_forgets_only_the_masked_integrals():
    ctl = make_controller(load_vehicle("quadrotor"), torch.float64)
    ctl.reset(torch.zeros(3, dtype=torch.bool))
    ctl.integral += 0.25
    ctl.reset(torch.tensor([True, False, True]))
    torch.testing.assert_close(
        ctl.integral[:, 0], torch.tensor([0.0, 0.25, 0.0], dtype=torch.float64)
    )


def test_the_factory_declares_every_gain_and_refuses_bad_ones():
    quad = load_vehicle("quadrotor")
    ctl = build_factory_controller(SPEC, quad, torch.float32, params={"kp_xy": 2.0})
    assert ctl.gains == GAINS | {"kp_xy": 2.0}
    with pytest.raises(FactoryError, match="does not accept parameter 'kp'"):
        build_factory_controller(SPEC, quad, torch.float32, params={"kp": 2.0})
    with pytest.raises(ValueError, match="mode must be one of"):
        build_factory_controller(SPEC, quad, torch.float32, params={"mode": "pid"})
    with pytest.raises(ValueError, match="max_tilt must be in"):
        build_factory_controller(SPEC, quad, torch.float32, params={"max_tilt": 2.0})


def test_the_declared_search_space_names_factory_parameters_around_the_defaults():
    from pathlib import Path

    from quad_sim.controller_factory import check_params, import_factory
    from training.search_space import SearchSpace

    space = SearchSpace.load(
        Path(__file__).resolve().parents[2] / "examples" / "cascaded_pid_space.yaml"
    )
    check_params(import_factory(SPEC), {p.name: p.low for p in space.parameters})
    assert set(space.names) | {"ff", "i_limit"} == set(GAINS)
    assert "ff" not in space.names and "i_limit" not in space.names  # fixed, not gains
    for p in space.parameters:
        assert p.low <= GAINS[p.name] <= p.high, p.name
    build_factory_controller(
        SPEC,
        load_vehicle("quadrotor"),
        torch.float32,
        params={p.name: p.high for p in space.parameters},
    )
