"""The fused closed-loop kernels (quad_eval.closed_loop) equal the separate kernels they
replace, bit for bit: observe_window = observe(window), step_and_score = step, point_state,
tracking_errors; and a rollout on them scores as the loop of separate kernels."""

import pytest
import torch

from quad_eval.closed_loop import observe_window, step_and_score
from quad_eval.controllers import build_controller
from quad_eval.metrics import EpisodeAccumulator
from quad_eval.objective import ObjectiveConfig, tracking_errors
from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.control_interface import observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import make_episodes
from quad_sim.state import point_state
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR

DTYPES = (torch.float32, torch.float64)


def _batch(vehicle, dtype, n=37):
    eps = make_episodes("lissajous", 4, range(n), purpose="val", dtype=dtype)
    plant = eps.plant(vehicle, 0.3)
    state = eps.initial_state(plant, track_ee=vehicle.is_manipulator)
    g = torch.Generator().manual_seed(1)
    t = (torch.rand(n, generator=g, dtype=torch.float64) * 9).to(dtype)
    return eps, plant, state, t


def _equal_points(a, b):
    for name in ("position_w", "velocity_w", "yaw", "omega_w", "rotation_wb"):
        assert torch.equal(getattr(a, name), getattr(b, name)), name


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("vehicle", [QUADROTOR, AERIAL_MANIPULATOR], ids=lambda v: v.name)
def test_observe_window_equals_observe_of_the_window(vehicle, dtype):
    eps, plant, state, t = _batch(vehicle, dtype)
    fused = observe_window(state, plant.ee_offset_b, eps.trajectory, t, 10, 0.02)
    separate = observe(state, plant.ee_offset_b, eps.trajectory.window(t, 10, 0.02), t)
    assert torch.equal(fused.reference.goals, separate.reference.goals)
    assert torch.equal(fused.reference.rate, separate.reference.rate)
    _equal_points(fused.com, separate.com)
    _equal_points(fused.ee, separate.ee)
    assert (fused.ee is fused.com) == (not vehicle.is_manipulator)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("model", ["simple", "realistic"])
def test_step_and_score_equals_step_point_state_and_errors(model, dtype):
    eps, plant, state, t = _batch(AERIAL_MANIPULATOR, dtype)
    g = torch.Generator().manual_seed(2)
    command = (torch.rand(state.num, 4, generator=g, dtype=torch.float64) * 2 - 0.5).to(dtype)
    command[:, 0] = command[:, 0].abs() * 30
    command[5] = float("nan")  # fails: state frozen, flagged
    config = DynamicsConfig(model=model)
    offset = plant.ee_offset_b
    new, point, errors = step_and_score(
        plant, state, command, config, 2, eps.trajectory, t + 0.02, offset
    )
    ref = step(plant, state, command, config, 2)
    ref_point = point_state(ref, offset)
    ref_errors = tracking_errors(ref_point, eps.trajectory.window(t + 0.02, 0, 0.02))
    for name in ("position_w", "velocity_w", "quaternion_wb", "omega_b", "rotor_speed", "failed"):
        assert torch.equal(getattr(new, name), getattr(ref, name)), name
    assert bool(new.failed[5]) and int(new.failed.sum()) == 1
    _equal_points(point, ref_point)
    for name in ("position", "yaw", "velocity", "omega"):
        assert torch.equal(getattr(errors, name), getattr(ref_errors, name)), name


def test_rollout_scores_as_the_loop_of_separate_kernels():
    """50 control steps of GC on the manipulator (EE tracked, realistic dynamics, DR), float64:
    the fused rollout's per-episode metrics equal those of the separate-kernel loop."""
    vehicle, dtype, n, steps = AERIAL_MANIPULATOR, torch.float64, 24, 50
    config = RolloutConfig(
        vehicle, dynamics=DynamicsConfig(model="realistic"), dr_level=0.3, steps=steps
    )
    eps = make_episodes("lissajous", 2, range(n), dtype=dtype)
    ctrl = build_controller("gc", "GC-Opt-Liss-FF", vehicle, dtype=dtype)
    fused = rollout(ctrl, eps, config).metrics
    plant = eps.plant(vehicle, 0.3)
    state = eps.initial_state(plant, track_ee=True)
    ctrl.reset(torch.ones(n, dtype=torch.bool))
    acc = EpisodeAccumulator(n, ObjectiveConfig())
    for k in range(steps):
        t = torch.full((n,), k * 0.02, dtype=dtype)
        command = ctrl.act(observe(state, plant.ee_offset_b, eps.trajectory.window(t), t))
        state = step(plant, state, command, config.dynamics, 2)
        acc.add(
            tracking_errors(
                point_state(state, plant.ee_offset_b), eps.trajectory.window(t + 0.02, 0)
            ),
            state.failed,
        )
    separate = acc.result()
    for name in ("reward", "pos_rmse", "yaw_rmse", "failed"):
        assert torch.equal(getattr(fused, name), getattr(separate, name)), name


@pytest.mark.parametrize("dtype", DTYPES)
def test_one_launch_accumulator_equals_the_torch_one(dtype):
    """EpisodeAccumulator.add in one launch (objective.accumulate_step: no history, extra
    tolerances or terms) scores as its torch path (taken with keep_history): rewards, RMSEs,
    failures and the failure step, with divergence by distance, by NaN and by failed_state.
    The rewards agree to float64 round-off; in float32 the RMSEs to float32's (the kernel's
    |e_p| is not torch's norm, ~2e-8 relative)."""
    from quad_eval.objective import StepErrors

    n, steps = 9, 30
    g = torch.Generator().manual_seed(7)
    fast = EpisodeAccumulator(n, ObjectiveConfig(kernel="linear", delta_p=0.3))
    torch_path = EpisodeAccumulator(
        n, ObjectiveConfig(kernel="linear", delta_p=0.3), keep_history=True
    )
    for k in range(steps):
        e = (torch.randn(n, 10, generator=g, dtype=torch.float64) * 0.5).to(dtype)
        e[0, 0] = 4.0 + k  # crosses 10 m at k = 6
        if k == 11:
            e[1, 3] = float("nan")
        failed_state = torch.zeros(n, dtype=torch.bool)
        failed_state[2] = k >= 20
        errors = StepErrors(e[:, 0:3], e[:, 3], e[:, 4:7], e[:, 7:10])
        torch.testing.assert_close(
            fast.add(errors, failed_state), torch_path.add(errors, failed_state), rtol=1e-12, atol=0
        )
    a, b = fast.result(), torch_path.result()
    assert a.failed[:3].all() and not a.failed[3:].any()
    assert fast.failed_step[:3].tolist() == [6, 11, 20] == torch_path.failed_step[:3].tolist()
    torch.testing.assert_close(a.reward, b.reward, rtol=1e-12, atol=0)
    rtol = 1e-12 if dtype == torch.float64 else 1e-6
    for name in ("pos_rmse", "yaw_rmse"):
        torch.testing.assert_close(getattr(a, name), getattr(b, name), rtol=rtol, atol=0)
    assert torch.equal(a.failed, b.failed)
