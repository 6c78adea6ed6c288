"""The observation kernel (quad_rl.observation) against the eager-torch oracle
(tests/oracle/observation_torch.py): every layout, both observed points, tilted vehicles."""

import pytest
import torch

from quad_rl import observation as obs
from quad_sim.control_interface import observe
from quad_sim.state import make_state
from quad_sim.tasks import ReferenceWindow
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR
from tests.oracle import observation_torch as oracle
from tests.oracle.compare import relative_error


def _observation(n, dtype, vehicle, seed=0):
    g = torch.Generator().manual_seed(seed)

    def rnd(*shape, s=1.0):
        return (s * torch.randn(*shape, generator=g, dtype=torch.float64)).to(dtype)

    state = make_state(rnd(n, 3, s=3.0), rnd(n, 3), rnd(n, 4), rnd(n, 3))
    window = ReferenceWindow(rnd(n, 11, 4, s=4.0), rnd(n, 4))
    offset = torch.tensor(vehicle.ee_offset, dtype=dtype)
    return observe(state, offset, window, torch.zeros(n, dtype=dtype)), offset


@pytest.mark.parametrize("vehicle", [QUADROTOR, AERIAL_MANIPULATOR], ids=lambda v: v.name)
@pytest.mark.parametrize("mode", ["ff", "none"])
@pytest.mark.parametrize("point", ["ee", "com"])
@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-14), (torch.float32, 2e-6)])
def test_observation_matches_the_oracle(vehicle, mode, point, dtype, tol):
    o, offset = _observation(129, dtype, vehicle)
    layout = obs.ObservationLayout(mode, point)
    got = obs.build_observation(o, layout, offset)
    ref = oracle.build_observation(o, oracle.ObservationLayout(mode, point), offset)
    assert got.shape == ref.shape == (129, layout.size) and got.dtype == dtype
    assert relative_error(got, ref) <= tol


def test_com_reference_matches_the_oracle():
    o, offset = _observation(33, torch.float64, AERIAL_MANIPULATOR)
    a = obs.com_reference(o.reference, offset)
    b = oracle.com_reference(o.reference, offset)
    assert relative_error(a.goals, b.goals) <= 1e-14
    assert relative_error(a.rate, b.rate) <= 1e-14


@pytest.mark.parametrize("vehicle", [QUADROTOR, AERIAL_MANIPULATOR], ids=lambda v: v.name)
@pytest.mark.parametrize("mode", ["ff", "none"])
@pytest.mark.parametrize("point", ["ee", "com"])
@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_fused_env_observation_equals_build_observation(vehicle, mode, point, dtype):
    """observation_at (window + point + observation in one launch, the RL environment's) is
    build_observation(observe(state, window)) bit for bit."""
    from quad_sim.episodes import make_episodes

    eps = make_episodes("lissajous", 1, range(29), purpose="train", dtype=dtype)
    plant = eps.plant(vehicle, 0.2)
    state = eps.initial_state(plant, track_ee=vehicle.is_manipulator)
    t = torch.linspace(0.0, 9.0, 29, dtype=dtype)
    layout = obs.ObservationLayout(mode, point)
    h = layout.horizon if mode == "ff" else 0
    expected = obs.build_observation(
        observe(state, plant.ee_offset_b, eps.trajectory.window(t, h), t), layout, plant.ee_offset_b
    )
    fused = obs.observation_at(state, eps.trajectory, t, layout, plant.ee_offset_b)
    assert fused.shape == (29, layout.size)
    assert torch.equal(fused, expected)
