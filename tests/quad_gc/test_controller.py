"""GeometricController behind the shared Controller interface."""

import pytest
import torch

from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import GainSet, load_gains
from quad_sim.control_interface import observe
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR

MAN = dict(kp_xy=16.0, kp_z=25.0, kv_xy=8.0, kv_z=10.0, kR_xy=400.0, kR_z=9.0, kw_xy=40.0, kw_z=6.0)


def _obs(n=6, vehicle=QUADROTOR, t=0.0):
    eps = make_episodes("lissajous", 0, range(n), purpose="tune")
    plant = eps.plant(vehicle)
    state = eps.initial_state(plant)
    time = torch.full((n,), t)
    return observe(state, plant.ee_offset_b, eps.trajectory.window(time), time)


def test_wrench_is_saturated_to_the_nominal_platform_limits():
    g = GainSet(**{**MAN, "kR_xy": 1000.0, "kp_xy": 50.0}, vehicle="quadrotor")
    w = GeometricController(g, QUADROTOR).act(_obs(64))
    assert w.shape == (64, 4) and torch.isfinite(w).all()
    assert (w[:, 0] >= 0).all() and (w[:, 0] <= QUADROTOR.max_thrust + 1e-5).all()
    lim = torch.tensor(QUADROTOR.moment_limits)
    assert (w[:, 1:].abs() <= lim + 1e-7).all()


def test_reset_mask_clears_only_the_masked_integrators():
    g = GainSet(**MAN, ki_xy=5.0, ki_z=5.0, mode="pid", vehicle="quadrotor")
    c = GeometricController(g, QUADROTOR)
    c.reset(torch.ones(6, dtype=torch.bool))
    obs = _obs(6)
    for _ in range(3):
        c.act(obs)
    before = c.integral.clone()
    assert before.abs().sum() > 0
    mask = torch.tensor([True, False, True, False, False, False])
    c.reset(mask)
    assert not c.integral[mask].any()
    assert torch.equal(c.integral[~mask], before[~mask])


def test_per_vehicle_gain_batches_equal_individual_controllers():
    sets = [
        GainSet(**MAN, vehicle="quadrotor"),
        GainSet(**{**MAN, "kp_xy": 30.0, "kw_z": 2.0}, vehicle="quadrotor"),
    ]
    obs = _obs(3)
    batched = GeometricController(gain_tensors(sets, repeat=3), QUADROTOR, mode="ff")
    obs2 = observe(*(_stack(obs)))
    w = batched.act(obs2)
    for i, s in enumerate(sets):
        single = GeometricController(s, QUADROTOR).act(obs)
        assert torch.allclose(w[3 * i : 3 * i + 3], single, atol=1e-6)


def _stack(obs):
    from quad_sim.state import State
    from quad_sim.tasks import ReferenceWindow

    s = obs.state
    state = State(
        *(
            torch.cat((x, x))
            for x in (
                s.position_w,
                s.velocity_w,
                s.quaternion_wb,
                s.omega_b,
                s.rotor_speed,
                s.failed,
            )
        )
    )
    ref = ReferenceWindow(
        torch.cat((obs.reference.goals,) * 2), torch.cat((obs.reference.rate,) * 2)
    )
    return state, torch.zeros(3), ref, torch.cat((obs.time, obs.time))


def test_vehicle_mismatch_and_bad_options_fail():
    with pytest.raises(ValueError, match="made for vehicle 'quadrotor', not 'aerial_manipulator'"):
        GeometricController(load_gains("GC-Man", "quadrotor"), AERIAL_MANIPULATOR)
    with pytest.raises(ValueError, match="mode is required"):
        GeometricController(gain_tensors(GainSet(**MAN)), QUADROTOR)
    with pytest.raises(ValueError, match="mode 'pid' needs integral gains"):
        GeometricController(GainSet(**MAN), QUADROTOR, mode="pid")
    with pytest.raises(ValueError, match="reference_point"):
        GeometricController(GainSet(**MAN), QUADROTOR, reference_point="tip")


def test_manipulator_controller_converts_the_ee_reference():
    g = load_gains("GC-Man", "aerial_manipulator")
    obs = _obs(4, AERIAL_MANIPULATOR)
    w_ee = GeometricController(g, AERIAL_MANIPULATOR).act(obs)
    w_com = GeometricController(g, AERIAL_MANIPULATOR, reference_point="com").act(obs)
    assert not torch.allclose(w_ee, w_com)
