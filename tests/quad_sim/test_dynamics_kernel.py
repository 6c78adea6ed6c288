"""The Warp physics kernel (quad_sim.dynamics) against the eager-torch oracle
(tests/oracle/dynamics_torch.py): float64 to 1e-9 relative over 500 steps, float32 close, on
domain-randomised plants, saturating commands and the non-finite guard."""

import dataclasses

import pytest
import torch

from quad_sim import dynamics
from quad_sim.rotation import yaw_to_quat
from quad_sim.state import make_plant, make_state
from quad_sim.vehicles import GRAVITY, QUADROTOR
from tests.oracle import dynamics_torch as oracle
from tests.oracle.compare import relative_error

FIELDS = ("position_w", "velocity_w", "quaternion_wb", "omega_b", "rotor_speed")


def _setup(n, dtype, seed=0, vehicle=QUADROTOR):
    g = torch.Generator().manual_seed(seed)
    scale = 1 + 0.4 * (2 * torch.rand(n, 5, generator=g, dtype=torch.float64) - 1)
    plant = make_plant(vehicle, n, scale=scale, dtype=dtype)
    state = make_state(
        torch.randn(n, 3, generator=g, dtype=torch.float64).to(dtype),
        0.5 * torch.randn(n, 3, generator=g, dtype=torch.float64).to(dtype),
        yaw_to_quat(torch.rand(n, generator=g, dtype=torch.float64) * 6 - 3).to(dtype),
        0.1 * torch.randn(n, 3, generator=g, dtype=torch.float64).to(dtype),
        plant.hover_rotor_speed(),
    )
    return plant, state, g


def _command(plant, state, g, k):
    """A bounded command: hover thrust plus attitude damping and random excitation, some of it
    beyond the box limits (saturation)."""
    n, dtype = plant.num, plant.mass.dtype
    noise = torch.randn(n, 4, generator=g, dtype=torch.float64).to(dtype)
    cmd = torch.empty(n, 4, dtype=dtype)
    cmd[:, 0] = plant.mass * GRAVITY * (1 + 0.6 * noise[:, 0])
    cmd[:, 1:] = -0.02 * state.omega_b - 0.05 * state.quaternion_wb[:, :3] + 0.3 * noise[:, 1:]
    return cmd


@pytest.mark.parametrize(
    "model,tau_m", [("simple", 0.017), ("realistic", 0.017), ("realistic", 0.0)]
)  # 0: the limit of no motor lag
def test_float64_kernel_matches_the_oracle_over_500_steps(model, tau_m):
    config = dynamics.DynamicsConfig(model=model)
    vehicle = dataclasses.replace(QUADROTOR, motor_time_constant=tau_m)
    plant, state, g = _setup(64, torch.float64, vehicle=vehicle)
    ref = state
    worst = 0.0
    for k in range(500):
        cmd = _command(plant, ref, g, k)
        if k == 250:  # the non-finite guard: these vehicles freeze from here on
            cmd[3, 1] = float("nan")
            cmd[7, 0] = float("inf")
        state = dynamics.step(plant, state, cmd, config, substeps=2)
        ref = oracle.step(plant, ref, cmd, config, substeps=2)
        assert torch.equal(state.failed, ref.failed)
        worst = max(worst, *(relative_error(getattr(state, f), getattr(ref, f)) for f in FIELDS))
    assert worst <= 1e-9
    assert state.failed.sum() == 2 and bool(state.failed[3]) and bool(state.failed[7])


@pytest.mark.parametrize("model", ["simple", "realistic"])
def test_float32_kernel_stays_close_to_the_float64_oracle(model):
    config = dynamics.DynamicsConfig(model=model)
    plant64, ref, g = _setup(32, torch.float64)
    plant32, _, _ = _setup(32, torch.float32)
    state = ref.to(dtype=torch.float32)
    for k in range(100):
        cmd = _command(plant64, ref, g, k)
        state = dynamics.step(plant32, state, cmd.float(), config, substeps=2)
        ref = oracle.step(plant64, ref, cmd, config, substeps=2)
    for f in FIELDS:
        assert relative_error(getattr(state, f), getattr(ref, f)) <= 1e-4, f


def test_helpers_match_the_oracle():
    plant, state, g = _setup(16, torch.float64)
    wrench = torch.randn(16, 4, generator=g, dtype=torch.float64) * torch.tensor(
        [10.0, 0.8, 0.8, 0.05], dtype=torch.float64
    )
    for name in ("clip_wrench", "rotor_speeds_for"):
        got = getattr(dynamics, name)(plant, wrench)
        assert relative_error(got, getattr(oracle, name)(plant, wrench)) <= 1e-14, name
    speeds = 2500 * torch.rand(16, 4, generator=g, dtype=torch.float64)
    got = dynamics.wrench_from_rotors(plant, speeds)
    assert relative_error(got, oracle.wrench_from_rotors(plant, speeds)) <= 1e-14


def test_kernel_accepts_strided_views_and_an_empty_batch():
    plant, state, g = _setup(8, torch.float64)
    cmd = _command(plant, state, g, 0)
    packed = torch.cat(
        [state.position_w, state.velocity_w, state.quaternion_wb, state.omega_b, state.rotor_speed],
        1,
    )
    strided = dynamics.State(
        packed[:, 0:3],
        packed[:, 3:6],
        packed[:, 6:10],
        packed[:, 10:13],
        packed[:, 13:17],
        state.failed,
    )
    a = dynamics.step(plant, strided, cmd, dynamics.DynamicsConfig())
    b = oracle.step(plant, state, cmd, dynamics.DynamicsConfig())
    assert relative_error(a.position_w, b.position_w) <= 1e-14
    empty = state.index(torch.zeros(8, dtype=torch.bool))
    out = dynamics.step(
        plant.__class__(**{**plant.__dict__}), empty, cmd[:0], dynamics.DynamicsConfig()
    )
    assert out.position_w.shape == (0, 3)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
def test_cuda_kernel_matches_cpu():
    config = dynamics.DynamicsConfig(model="realistic")
    plant, state, g = _setup(256, torch.float64)
    cmd = _command(plant, state, g, 0)
    cpu = dynamics.step(plant, state, cmd, config, substeps=2)
    to = dict(device="cuda")
    plant_c = plant.__class__(
        **{k: (v.to(**to) if isinstance(v, torch.Tensor) else v) for k, v in plant.__dict__.items()}
    )
    gpu = dynamics.step(plant_c, state.to(device="cuda"), cmd.cuda(), config, substeps=2)
    for f in FIELDS:
        assert relative_error(getattr(gpu, f).cpu(), getattr(cpu, f)) <= 1e-12


def test_without_motor_lag_the_rotors_reach_the_commanded_speed_within_a_step():
    """tau_m = 0: after one physics step under a constant command the rotor speeds are the
    commanded ones exactly (tau_m = 17 ms: 56 % of the gap is left after 10 ms)."""
    out = {}
    for tau in (0.0, 0.017):
        vehicle = dataclasses.replace(QUADROTOR, motor_time_constant=tau)
        plant, state, _ = _setup(4, torch.float64, vehicle=vehicle)
        cmd = torch.tensor(
            [[1.3 * QUADROTOR.mass * GRAVITY, 0.0, 0.0, 0.0]] * 4, dtype=torch.float64
        )
        after = dynamics.step(plant, state, cmd, dynamics.DynamicsConfig(model="realistic"))
        target = oracle.rotor_speeds_for(plant, oracle.clip_wrench(plant, cmd))
        out[tau] = ((after.rotor_speed - target) / (state.rotor_speed - target)).abs().max()
    assert out[0.0] == 0.0
    assert float(out[0.017]) == pytest.approx(0.555, abs=0.01)  # exp(-0.01 / 0.017)
