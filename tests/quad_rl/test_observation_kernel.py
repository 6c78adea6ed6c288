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
