"""Episodes (quad_sim.episodes): a pure function of (task, seed, index, purpose); sampled ranges
of SPEC.md; determinism, batch independence, dtypes and devices; domain randomisation; initial
states."""

import math

import numpy as np
import pytest
import torch

from quad_sim.episodes import episode_uniforms, make_episodes
from quad_sim.rotation import yaw_of
from quad_sim.state import point_state
from quad_sim.vehicles import AERIAL_MANIPULATOR, GRAVITY, QUADROTOR

PI = math.pi
N = 4096
FIELDS = ("position_offset", "velocity_offset", "yaw", "omega_b", "dr_unit")
TRAJ_FIELDS = ("amplitude", "frequency", "phase", "offset")


def tensors(batch):
    out = {name: getattr(batch, name) for name in FIELDS}
    out.update({name: getattr(batch.trajectory, name) for name in TRAJ_FIELDS})
    return out


@pytest.fixture(scope="module")
def liss():
    return make_episodes("lissajous", seed=3, indices=range(N), dtype=torch.float64)


@pytest.fixture(scope="module")
def hover():
    return make_episodes("hover", seed=3, indices=range(N), dtype=torch.float64)


def assert_fills(x: torch.Tensor, lo: float, hi: float):
    """All samples inside [lo, hi] and the range is covered (N = 4096 uniforms)."""
    assert x.min() >= lo and x.max() <= hi
    width = hi - lo
    assert x.min() < lo + 0.01 * width and x.max() > hi - 0.01 * width
    assert abs(float(x.mean()) - (lo + hi) / 2) < 0.03 * width


def test_lissajous_ranges(liss):
    traj = liss.trajectory
    for c in range(3):
        assert_fills(traj.amplitude[:, c], -2, 2)
        assert_fills(traj.frequency[:, c], -3, 3)
        assert_fills(traj.offset[:, c], -2, 2)
        assert_fills(liss.position_offset[:, c], -0.5, 0.5)
        assert_fills(liss.velocity_offset[:, c], -0.1, 0.1)
        assert_fills(liss.omega_b[:, c], -0.1, 0.1)
    assert_fills(traj.amplitude[:, 3], -2, 2)
    assert_fills(traj.frequency[:, 3], -2, 2)
    assert_fills(traj.offset[:, 3], -PI, PI)
    for c in range(4):
        assert_fills(traj.phase[:, c], -PI, PI)
    assert_fills(liss.yaw, -PI, PI)


def test_hover_ranges(hover):
    traj = hover.trajectory
    assert torch.count_nonzero(traj.amplitude) == 0
    for c in range(3):
        assert_fills(traj.offset[:, c], -2, 2)
        assert_fills(traj.frequency[:, c], -2, 2)
        assert_fills(hover.position_offset[:, c], -2, 2)
    assert_fills(traj.offset[:, 3], -PI, PI)
    assert_fills(hover.yaw, -PI, PI)
    assert torch.count_nonzero(hover.velocity_offset) == 0
    assert torch.count_nonzero(hover.omega_b) == 0


def test_components_are_independent(liss):
    """All 29 random slots of an episode are mutually uncorrelated (|r| < 0.06 at N = 4096)."""
    u = episode_uniforms("lissajous", 3, np.arange(N))
    assert u.min() >= 0 and u.max() < 1
    corr = np.corrcoef(u.T)
    off_diagonal = corr[~np.eye(corr.shape[0], dtype=bool)]
    assert np.abs(off_diagonal).max() < 0.06
    # and episodes differ from one another
    assert len({tuple(row) for row in u.round(12)}) == N


def test_deterministic(liss):
    again = make_episodes("lissajous", seed=3, indices=range(N), dtype=torch.float64)
    for name, value in tensors(again).items():
        assert torch.equal(value, tensors(liss)[name]), name


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_episode_alone_equals_episode_in_a_batch_of_4096(dtype):
    batch = make_episodes("lissajous", seed=11, indices=range(N), dtype=dtype)
    for k in (0, 1, 2047, 4095):
        alone = make_episodes("lissajous", seed=11, indices=[k], dtype=dtype)
        assert alone.indices.tolist() == [k]
        for name, value in tensors(alone).items():
            assert torch.equal(value[0], tensors(batch)[name][k]), (k, name)
    # an arbitrary subset and order, and the scalar form of indices
    subset = make_episodes("lissajous", seed=11, indices=[4000, 5, 17], dtype=dtype)
    assert torch.equal(subset.trajectory.amplitude, batch.trajectory.amplitude[[4000, 5, 17]])
    scalar = make_episodes("lissajous", seed=11, indices=5, dtype=dtype)
    assert torch.equal(scalar.yaw, batch.yaw[[5]])
    # EpisodeBatch.index selects the same sub-batch
    picked = batch.index(torch.tensor([4000, 5, 17]))
    for name, value in tensors(picked).items():
        assert torch.equal(value, tensors(subset)[name]), name


def test_float32_is_the_rounded_float64_episode(liss):
    single = make_episodes("lissajous", seed=3, indices=range(N), dtype=torch.float32)
    for name, value in tensors(single).items():
        assert value.dtype == torch.float32
        assert torch.equal(value, tensors(liss)[name].float()), name


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
def test_cuda_episodes_equal_cpu_episodes(liss):
    gpu = make_episodes("lissajous", seed=3, indices=range(N), dtype=torch.float64, device="cuda")
    for name, value in tensors(gpu).items():
        assert value.device.type == "cuda"
        assert torch.equal(value.cpu(), tensors(liss)[name]), name


def test_purposes_seeds_and_tasks_give_different_episodes(liss):
    def amp(**kw):
        args = dict(task="lissajous", seed=3, indices=range(64), dtype=torch.float64) | kw
        return make_episodes(**args).trajectory.amplitude

    base = amp()
    assert torch.equal(base, liss.trajectory.amplitude[:64])
    assert make_episodes("lissajous", 3, range(4)).purpose == "eval"  # the default
    others = [amp(purpose="tune"), amp(purpose="train"), amp(purpose="val"), amp(seed=4)]
    for other in others:
        assert not torch.isclose(other, base).any()
    for i in range(3):  # the four streams are pairwise disjoint
        for j in range(i + 1, 3):
            assert not torch.isclose(others[i], others[j]).any()
    u_hover = episode_uniforms("hover", 3, np.arange(64))
    u_liss = episode_uniforms("lissajous", 3, np.arange(64))
    assert not np.isclose(u_hover, u_liss).any()


def test_invalid_arguments_raise():
    with pytest.raises(ValueError, match="purpose"):
        make_episodes("lissajous", 0, [0], purpose="test")
    with pytest.raises(ValueError, match="seed"):
        make_episodes("lissajous", -1, [0])
    with pytest.raises(ValueError, match="indices"):
        make_episodes("lissajous", 0, [3, -1])
    with pytest.raises(ValueError, match="unknown task"):
        make_episodes("circle", 0, [0])


# --------------------------------------------------------------------------- domain randomisation
@pytest.mark.parametrize("level", [0.0, 0.2, 0.4])
def test_domain_randomisation_samples_stay_in_range(liss, level):
    """Mass, J_xx, J_yy, J_zz and T/W each get an independent U[1-p, 1+p] factor (SPEC.md)."""
    scale = liss.dr_scale(level)
    assert scale.shape == (N, 5)
    if level == 0.0:
        assert torch.equal(scale, torch.ones_like(scale))
    else:
        for c in range(5):
            assert_fills(scale[:, c], 1 - level, 1 + level)
        corr = np.corrcoef(scale.numpy().T)
        assert np.abs(corr[~np.eye(5, dtype=bool)]).max() < 0.06
    plant = liss.plant(QUADROTOR, level)
    lo, hi = 1 - level - 1e-12, 1 + level + 1e-12
    mass_scale = plant.mass / QUADROTOR.mass
    assert ((mass_scale >= lo) & (mass_scale <= hi)).all()
    inertia_scale = plant.inertia / torch.tensor(QUADROTOR.inertia, dtype=torch.float64)
    assert ((inertia_scale >= lo) & (inertia_scale <= hi)).all()
    assert torch.allclose(inertia_scale, scale[:, 1:4])  # one factor per axis
    if level > 0:  # the axes really differ (the old model scaled J by one factor)
        assert (inertia_scale[:, 0] - inertia_scale[:, 1]).abs().max() > level
    thrust_to_weight = plant.max_thrust / (plant.mass * GRAVITY) / QUADROTOR.thrust_to_weight
    assert ((thrust_to_weight >= lo) & (thrust_to_weight <= hi)).all()
    assert torch.allclose(mass_scale, scale[:, 0]) and torch.allclose(thrust_to_weight, scale[:, 4])
    # the hover rotor speed holds the randomised weight
    hover_thrust = 4 * plant.thrust_coefficient * plant.hover_rotor_speed()[:, 0] ** 2
    assert torch.allclose(hover_thrust, plant.mass * GRAVITY)


def test_domain_randomisation_level_must_be_a_fraction(liss):
    with pytest.raises(ValueError, match="domain randomisation level"):
        liss.dr_scale(1.0)
    with pytest.raises(ValueError, match="domain randomisation level"):
        liss.dr_scale(-0.1)


# --------------------------------------------------------------------------- initial states
def test_initial_state_of_a_quadrotor_puts_the_com_at_the_offset_reference(liss):
    batch = liss.index(slice(0, 256))
    plant = batch.plant(QUADROTOR)
    state = batch.initial_state(plant)
    g0 = batch.trajectory.at(0.0)
    assert torch.allclose(state.position_w, g0[:, :3] + batch.position_offset, atol=1e-12)
    # v(0) = v_d(0) + U (SPEC.md, as the authors' code): near the moving reference, not at rest
    v_d0 = batch.trajectory.derivatives(0.0, 1)[:, 1, :3]
    assert torch.allclose(state.velocity_w, v_d0 + batch.velocity_offset, atol=1e-12)
    assert (state.velocity_w - v_d0).abs().max() <= 0.1
    assert state.velocity_w.norm(dim=1).mean() > 1.0  # the reference moves at ~2 m/s
    assert torch.equal(state.omega_b, batch.omega_b)
    rot = state.rotation_wb
    assert torch.allclose(rot[:, 2, 2], torch.ones(256, dtype=torch.float64))  # level
    assert torch.allclose(yaw_of(rot), batch.yaw, atol=1e-12)
    assert torch.allclose(state.rotor_speed, plant.hover_rotor_speed())
    assert not state.failed.any()


def test_initial_state_of_a_manipulator_puts_the_end_effector_at_the_offset_reference(liss):
    batch = liss.index(slice(0, 256))
    plant = batch.plant(AERIAL_MANIPULATOR)
    target = batch.trajectory.at(0.0)[:, :3] + batch.position_offset
    state = batch.initial_state(plant)
    ee = point_state(state, plant.ee_offset_b)
    assert torch.allclose(ee.position_w, target, atol=1e-12)
    assert torch.allclose(
        (state.position_w - target).norm(dim=1), torch.full((256,), 0.16, dtype=torch.float64)
    )
    v_target = batch.trajectory.derivatives(0.0, 1)[:, 1, :3] + batch.velocity_offset
    assert torch.allclose(ee.velocity_w, v_target, atol=1e-12)  # EE starts at v_d(0) + U
    assert not torch.allclose(state.velocity_w, v_target, atol=1e-3)  # COM differs by w x r
    com_tracked = batch.initial_state(plant, track_ee=False)
    assert torch.allclose(com_tracked.position_w, target, atol=1e-12)
    assert torch.allclose(com_tracked.velocity_w, v_target, atol=1e-12)


def test_hover_starts_at_rest():
    batch = make_episodes("hover", 3, range(64), dtype=torch.float64)
    state = batch.initial_state(batch.plant(AERIAL_MANIPULATOR))
    assert torch.count_nonzero(state.velocity_w) == 0 and torch.count_nonzero(state.omega_b) == 0
