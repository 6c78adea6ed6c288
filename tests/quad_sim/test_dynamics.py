"""Physics of the batched dynamics (quad_sim.dynamics) checked against analytic solutions,
conservation laws, an independent fine integration and the end-effector kinematics.

Tolerances are stated per test; "float64" tests use the package in double precision so that the
tolerance measures the physics / the integrator, not round-off."""

import dataclasses
import math

import pytest
import torch

from quad_sim.dynamics import (
    DynamicsConfig,
    clip_wrench,
    rotor_speeds_for,
    step,
    wrench_from_rotors,
)
from quad_sim.rotation import quat_to_matrix, yaw_to_quat
from quad_sim.state import make_plant, make_state, point_state
from quad_sim.vehicles import AERIAL_MANIPULATOR, GRAVITY, QUADROTOR

F64 = torch.float64
F32 = torch.float32
SIMPLE = DynamicsConfig(model="simple")
REALISTIC = DynamicsConfig(model="realistic")


def rest_state(n, dtype=F64, position=None, velocity=None, omega=None, yaw=None, rotor=None):
    """N vehicles (level unless yaw given), at the origin and at rest unless told otherwise."""
    zeros = torch.zeros(n, 3, dtype=dtype)
    quat = yaw_to_quat(torch.zeros(n, dtype=dtype) if yaw is None else yaw.to(dtype))
    return make_state(
        zeros.clone() if position is None else position.to(dtype),
        zeros.clone() if velocity is None else velocity.to(dtype),
        quat,
        zeros.clone() if omega is None else omega.to(dtype),
        rotor,
    )


def run(plant, state, command, config, steps):
    for _ in range(steps):
        state = step(plant, state, command, config)
    return state


# --------------------------------------------------------------------------- equilibria, free fall
@pytest.mark.parametrize("dtype,tol", [(F64, 1e-9), (F32, 2e-4)])
@pytest.mark.parametrize("config", [SIMPLE, REALISTIC], ids=["simple", "realistic"])
def test_hover_equilibrium_holds_for_3_s(config, dtype, tol):
    n = 3
    plant = make_plant(QUADROTOR, n, dtype=dtype)
    yaw = torch.tensor([0.0, 1.0, -2.5])
    position = torch.tensor([[0.0, 0.0, 1.0], [3.0, -2.0, 0.5], [-1.0, 4.0, 2.0]])
    state = rest_state(n, dtype, position=position, yaw=yaw, rotor=plant.hover_rotor_speed())
    hover = torch.zeros(n, 4, dtype=dtype)
    hover[:, 0] = plant.mass * GRAVITY
    final = run(plant, state, hover, config, 300)
    assert not final.failed.any()
    assert torch.allclose(final.position_w, state.position_w, atol=tol, rtol=0)
    assert final.velocity_w.abs().max() < tol
    assert final.omega_b.abs().max() < tol
    assert torch.allclose(final.quaternion_wb, state.quaternion_wb, atol=tol, rtol=0)
    assert torch.allclose(final.rotor_speed, plant.hover_rotor_speed(), rtol=1e-6)


@pytest.mark.parametrize("config", [SIMPLE, REALISTIC], ids=["simple", "realistic"])
def test_free_fall_matches_half_g_t_squared(config):
    """Zero thrust from rest (rotors stopped): z(t) = z0 + vz0 t - g t^2 / 2, x(t) = vx0 t.
    RK4 is exact for this quadratic; tolerance 1e-9 m over 2 s (float64)."""
    n = 2
    plant = make_plant(QUADROTOR, n, dtype=F64)
    velocity = torch.tensor([[0.0, 0.0, 0.0], [1.5, -0.5, 3.0]])
    state = rest_state(n, velocity=velocity, position=torch.tensor([[0.0, 0.0, 10.0]] * 2))
    final = run(plant, state, torch.zeros(n, 4, dtype=F64), config, 200)
    t = 2.0
    expected = torch.tensor([[0.0, 0.0, 10.0]] * 2, dtype=F64) + velocity.to(F64) * t
    expected[:, 2] -= 0.5 * GRAVITY * t**2
    assert torch.allclose(final.position_w, expected, atol=1e-9, rtol=0)
    assert torch.allclose(final.velocity_w[:, 2], velocity[:, 2].to(F64) - GRAVITY * t, atol=1e-9)


def test_constant_torque_about_each_principal_axis_gives_analytic_spin_up():
    """M about principal axis i from rest: omega_i = (M/J_i) t, angle = (M/J_i) t^2 / 2, no
    coupling into the other axes. Checked after 1 s (angles up to ~3 rad) to 1e-8 (float64)."""
    plant = make_plant(QUADROTOR, 3, dtype=F64)
    moment = torch.tensor([0.02, 0.01, 0.012], dtype=F64)
    command = torch.diag(moment)
    command = torch.cat((torch.zeros(3, 1, dtype=F64), command), 1)
    final = run(plant, rest_state(3), command, SIMPLE, 100)
    t = 1.0
    alpha = moment / torch.tensor(QUADROTOR.inertia, dtype=F64)
    assert torch.allclose(final.omega_b, torch.diag(alpha * t), atol=1e-10, rtol=0)
    angle = 0.5 * alpha * t**2
    expected_q = torch.zeros(3, 4, dtype=F64)
    expected_q[range(3), range(3)] = torch.sin(angle / 2)
    expected_q[:, 3] = torch.cos(angle / 2)
    assert angle.min() > 1.0  # a large rotation, not a linearisation
    assert torch.allclose(final.quaternion_wb, expected_q, atol=1e-8, rtol=0)


def test_torque_free_asymmetric_body_conserves_angular_momentum_and_energy():
    """Torque-free tumbling of the asymmetric reference inertia (including spin near body x,
    the unstable intermediate axis) for 10 s at 100 Hz: world angular momentum R J omega and kinetic
    energy omega^T J omega / 2 stay constant to a relative 1e-6 (float64)."""
    omega = torch.tensor([[2.0, 0.3, 1.5], [4.0, 0.05, 0.05], [-3.0, 2.0, 5.0], [6.0, -6.0, 1.0]])
    n = omega.shape[0]
    plant = make_plant(QUADROTOR, n, dtype=F64)
    inertia = plant.inertia

    def invariants(s):
        momentum_w = (s.rotation_wb @ (inertia * s.omega_b).unsqueeze(-1)).squeeze(-1)
        energy = 0.5 * (inertia * s.omega_b.square()).sum(1)
        return momentum_w, energy

    state = rest_state(n, omega=omega, yaw=torch.tensor([0.0, 0.5, 1.0, -2.0]))
    l0, e0 = invariants(state)
    final, lowest = state, float("inf")
    for _ in range(1000):
        final = step(plant, final, torch.zeros(n, 4, dtype=F64), SIMPLE)
        lowest = min(lowest, float(final.omega_b[1, 0]))
    l1, e1 = invariants(final)
    # The intermediate-axis spin really flips (the test exercises large attitude changes).
    assert lowest < -3.0
    assert ((l1 - l0).norm(dim=1) / l0.norm(dim=1)).max() < 1e-6
    assert ((e1 - e0).abs() / e0).max() < 1e-6


def test_rotation_stays_orthonormal_over_1e4_steps():
    """R^T R = I to 1e-6 (a few float32 ulps) and det R = 1 after 100, 1000 and 10^4 consecutive
    physics steps (100 s) of tumbling float32 vehicles under alternating moments: the quaternion
    is renormalised every step, so the error stays at round-off instead of accumulating.
    Without the renormalisation this fails at every checkpoint (measured on this scenario:
    |R^T R - I| = 1.7e-6, 6.2e-6 and 2.0e-5; 4.8e-4 after 10^5 steps), so 10^4 steps are
    enough; the former 10^5-step version took minutes and showed nothing more."""
    n = 16
    gen = torch.Generator().manual_seed(0)
    omega = 8 * (torch.rand(n, 3, generator=gen) - 0.5)
    plant = make_plant(QUADROTOR, n, dtype=F32)
    state = rest_state(n, F32, omega=omega, yaw=torch.linspace(-3, 3, n))
    commands = [torch.zeros(n, 4), torch.zeros(n, 4)]
    commands[1][:, 1:] = 0.002 * (torch.rand(n, 3, generator=gen) - 0.5)
    commands[0][:, 1:] = -commands[1][:, 1:]
    eye = torch.eye(3)
    errors = {}
    for k in range(10_000):
        state = step(plant, state, commands[(k // 500) % 2], SIMPLE)
        if k + 1 in (100, 1000, 10_000):
            rot = state.rotation_wb
            errors[k + 1] = float((rot.transpose(1, 2) @ rot - eye).abs().max())
    assert not state.failed.any()
    assert max(errors.values()) < 1e-6, errors
    assert torch.allclose(torch.linalg.det(state.rotation_wb), torch.ones(n), atol=1e-6)
    assert state.omega_b.abs().max() > 1.0  # still tumbling


# --------------------------------------------------------------------------- rotor model
def test_allocation_then_inverse_allocation_is_identity_inside_limits():
    plant = make_plant(QUADROTOR, 4096, dtype=F64)
    gen = torch.Generator().manual_seed(1)
    wrench = torch.rand(4096, 4, generator=gen, dtype=F64) * 2 - 1
    wrench[:, 0] = (wrench[:, 0] + 1) / 2 * plant.max_thrust
    wrench[:, 1:] *= plant.moment_limits
    omega_sq = (wrench @ plant.allocation_unit_inv.T) / plant.thrust_coefficient[:, None]
    inside = ((omega_sq >= 0) & (omega_sq <= QUADROTOR.max_rotor_speed**2)).all(1)
    assert inside.sum() > 500  # a good share of the wrench box is feasible
    w = wrench[inside]
    plant_in = make_plant(QUADROTOR, w.shape[0], dtype=F64)
    round_trip = wrench_from_rotors(plant_in, rotor_speeds_for(plant_in, w))
    assert torch.allclose(round_trip, w, atol=1e-12, rtol=1e-10)
    # and the other way round: speeds -> wrench -> speeds
    speeds = torch.rand(1000, 4, generator=gen, dtype=F64) * QUADROTOR.max_rotor_speed
    plant_s = make_plant(QUADROTOR, 1000, dtype=F64)
    again = rotor_speeds_for(plant_s, wrench_from_rotors(plant_s, speeds))
    assert torch.allclose(again, speeds, atol=1e-7, rtol=1e-9)


def test_rotor_constants_are_those_of_spec():
    """SPEC.md rotor model: all rotors at Omega_max give T/W = 3 (f_max = 5.886 N each); one
    rotor full and its opposite off give l f_max = 0.12 * 5.886 N m (more than the 0.5 N m box
    limit); two full rotors of one spin direction give 2 (k_m/k_t) f_max = 0.0162 * 2 * 5.886."""
    assert (QUADROTOR.arm_length, QUADROTOR.drag_ratio) == (0.12, 0.0162)
    assert QUADROTOR.motor_time_constant == 0.017
    plant = make_plant(QUADROTOR, 1, dtype=F64)
    w_max = QUADROTOR.max_rotor_speed
    full = wrench_from_rotors(plant, torch.full((1, 4), w_max, dtype=F64))[0]
    assert full[0].item() == pytest.approx(3.0 * 0.8 * GRAVITY, rel=1e-12)
    assert full[1:].abs().max() < 1e-12
    f_max = 3.0 * 0.8 * GRAVITY / 4
    roll = wrench_from_rotors(plant, torch.tensor([[0.0, 0.0, 0.0, w_max]], dtype=F64))[0]
    assert roll[1].item() == pytest.approx(0.12 * f_max, rel=1e-12)
    pitch = wrench_from_rotors(plant, torch.tensor([[w_max, 0.0, 0.0, 0.0]], dtype=F64))[0]
    assert pitch[2].item() == pytest.approx(0.12 * f_max, rel=1e-12)
    yaw = wrench_from_rotors(plant, torch.tensor([[0.0, w_max, 0.0, w_max]], dtype=F64))[0]
    assert yaw[3].item() == pytest.approx(2 * 0.0162 * f_max, rel=1e-12)


@pytest.mark.parametrize("yaw_moment", [0.025, -0.025, 1.0])
def test_hover_thrust_at_the_yaw_limit_saturates_no_rotor_and_keeps_the_thrust(yaw_moment):
    """Realistic dynamics: the wrench is box-clipped first (yaw to +-0.025 N m), then allocated.
    A hover thrust with full yaw needs rotor thrusts 1.962 +- 0.386 N, inside [0, 5.886] N, so
    no rotor saturates and the acting wrench equals the clipped command (thrust unchanged).
    Under the old derivation (k_m/k_t = 2.1 mm) the same command asked for 1.962 +- 2.94 N and
    crushed the thrust."""
    plant = make_plant(QUADROTOR, 1, dtype=F64)
    hover = 0.8 * GRAVITY
    command = torch.tensor([[hover, 0.0, 0.0, yaw_moment]], dtype=F64)
    target = rotor_speeds_for(plant, clip_wrench(plant, command))
    assert (target > 0).all() and (target < QUADROTOR.max_rotor_speed * 0.99).all()
    state = rest_state(1, rotor=plant.hover_rotor_speed())
    after = run(plant, state, command, REALISTIC, 100)  # 1 s >> tau_m
    acting = wrench_from_rotors(plant, after.rotor_speed)[0]
    clipped_yaw = max(-0.025, min(0.025, yaw_moment))
    assert acting[0].item() == pytest.approx(hover, rel=1e-9)
    assert acting[3].item() == pytest.approx(clipped_yaw, rel=1e-9)
    assert acting[1:3].abs().max() < 1e-12
    # Only the motor-lag transient (Omega^2 of the rotors speeding up and slowing down do not
    # cancel exactly while they move) costs a little climb rate: under 1 mm/s.
    assert abs(float(after.velocity_w[0, 2])) < 1e-3


@pytest.mark.parametrize("tau", [0.02, 0.03, 0.05])
def test_motor_step_response_reaches_63_percent_at_tau(tau):
    vehicle = dataclasses.replace(QUADROTOR, name="slow_motors", motor_time_constant=tau)
    plant = make_plant(vehicle, 1, dtype=F64)
    start = plant.hover_rotor_speed()
    state = rest_state(1, rotor=start)
    command = torch.tensor([[1.8 * 0.8 * GRAVITY, 0.0, 0.0, 0.0]], dtype=F64)
    target = rotor_speeds_for(plant, command)
    fraction = []
    for _ in range(round(3 * tau / 0.01)):
        state = step(plant, state, command, REALISTIC)
        fraction.append(float(((state.rotor_speed - start) / (target - start)).mean()))
    at_tau = fraction[round(tau / 0.01) - 1]
    assert at_tau == pytest.approx(1 - math.exp(-1), abs=1e-9)  # 63.2 %
    assert fraction[-1] == pytest.approx(1 - math.exp(-3), abs=1e-9)  # 95.0 % at 3 tau
    assert fraction[0] < at_tau


def test_realistic_vertical_climb_follows_the_motor_lag_analytically():
    """Hover rotors, thrust step to 1.5 m g: Omega(t) = Od + (O0 - Od) e^(-t/tau) on all four
    rotors, so v_z(t) = int_0^t (k_t 4 Omega^2 / m - g) has a closed form. 1 s, tol 1e-6 m/s;
    the Simple model (no lag) is measurably ahead."""
    plant = make_plant(QUADROTOR, 1, dtype=F64)
    o0 = float(plant.hover_rotor_speed()[0, 0])
    thrust = 1.5 * 0.8 * GRAVITY
    command = torch.tensor([[thrust, 0.0, 0.0, 0.0]], dtype=F64)
    od = float(rotor_speeds_for(plant, command)[0, 0])
    tau, k, m, t = QUADROTOR.motor_time_constant, float(plant.thrust_coefficient[0]), 0.8, 1.0
    d = o0 - od
    integral = (
        od**2 * t
        + 2 * od * d * tau * (1 - math.exp(-t / tau))
        + d**2 * tau / 2 * (1 - math.exp(-2 * t / tau))
    )
    vz = 4 * k * integral / m - GRAVITY * t
    state = rest_state(1, rotor=plant.hover_rotor_speed())
    final = run(plant, state, command, REALISTIC, 100)
    # RK4 integrates the exponential with dt / tau = 0.59: a Simpson-rule error of ~1e-6 m/s.
    assert float(final.velocity_w[0, 2]) == pytest.approx(vz, abs=5e-6)
    simple = run(plant, state, command, SIMPLE, 100)
    assert float(simple.velocity_w[0, 2]) - vz > 0.05  # lag costs ~ 0.5 g * 2 tau of climb rate


def test_simple_dynamics_saturates_the_commanded_wrench():
    plant = make_plant(QUADROTOR, 3, dtype=F64)
    command = torch.tensor(
        [[100.0, 10.0, -10.0, 1.0], [-5.0, -0.1, 0.2, -1.0], [5.0, 0.1, -0.2, 0.01]], dtype=F64
    )
    clipped = clip_wrench(plant, command)
    expected = torch.tensor(
        [[3 * 0.8 * GRAVITY, 0.5, -0.5, 0.025], [0.0, -0.1, 0.2, -0.025], [5.0, 0.1, -0.2, 0.01]],
        dtype=F64,
    )
    assert torch.allclose(clipped, expected, atol=1e-12)
    # The clipped thrust is what acts: one step level with no moments climbs at 2 g.
    thrust_only = command.clone()
    thrust_only[:, 1:] = 0
    after = step(plant, rest_state(3), thrust_only, SIMPLE)
    assert after.velocity_w[:, 2].tolist() == pytest.approx(
        [2 * GRAVITY * 0.01, -GRAVITY * 0.01, (5.0 / 0.8 - GRAVITY) * 0.01], abs=1e-12
    )


def test_realistic_dynamics_saturates_rotor_speeds():
    """Extreme random commands for 0.5 s: rotor speeds stay in [0, Omega_max], so the acting thrust
    stays within f_max and the moments within what the rotors can make (l f_max roll/pitch,
    2 (k_m/k_t) f_max yaw; the box clip bounds the targets, the lag can overshoot it briefly);
    a negative thrust command stops the rotors."""
    n = 64
    plant = make_plant(QUADROTOR, n, dtype=F64)
    gen = torch.Generator().manual_seed(2)
    state = rest_state(n, rotor=plant.hover_rotor_speed())
    w_max = QUADROTOR.max_rotor_speed
    for _ in range(50):
        command = (torch.rand(n, 4, generator=gen, dtype=F64) - 0.5) * torch.tensor(
            [200.0, 10.0, 10.0, 1.0], dtype=F64
        )
        state = step(plant, state, command, REALISTIC)
        assert state.rotor_speed.min() >= 0 and state.rotor_speed.max() <= w_max * (1 + 1e-12)
        wrench = wrench_from_rotors(plant, state.rotor_speed)
        assert (wrench[:, 0] <= plant.max_thrust * (1 + 1e-12)).all()
        f_max = QUADROTOR.rotor_max_thrust
        rotor_limits = torch.tensor(
            [QUADROTOR.arm_length * f_max] * 2 + [2 * QUADROTOR.drag_ratio * f_max], dtype=F64
        )
        assert (wrench[:, 1:].abs() <= rotor_limits * (1 + 1e-12)).all()
    assert not state.failed.any()
    full_thrust = torch.tensor([[1000.0, 0, 0, 0]], dtype=F64).expand(n, 4)
    full = run(plant, state, full_thrust, REALISTIC, 50)
    assert torch.allclose(full.rotor_speed, torch.full_like(full.rotor_speed, w_max), rtol=1e-6)
    off = run(plant, full, torch.tensor([[-1.0, 0, 0, 0]], dtype=F64).expand(n, 4), REALISTIC, 30)
    tau = QUADROTOR.motor_time_constant
    assert off.rotor_speed.max() < w_max * math.exp(-0.3 / tau) * 1.0001


# --------------------------------------------------------------------------- non-finite handling
@pytest.mark.parametrize("config", [SIMPLE, REALISTIC], ids=["simple", "realistic"])
def test_non_finite_command_or_state_is_flagged_per_vehicle_and_not_propagated(config):
    n = 5
    plant = make_plant(QUADROTOR, n, dtype=F64)
    state = rest_state(
        n, velocity=torch.tensor([[0.1, 0.0, 0.0]] * n), rotor=plant.hover_rotor_speed()
    )
    position = state.position_w.clone()
    position[2, 0] = float("inf")  # vehicle 2: non-finite state
    position[3] = 1e308  # vehicle 3: finite state that overflows when integrated
    velocity = state.velocity_w.clone()
    velocity[3] = 1e308
    state = make_state(position, velocity, state.quaternion_wb, state.omega_b, state.rotor_speed)
    command = torch.zeros(n, 4, dtype=F64)
    command[:, 0] = 0.8 * GRAVITY
    command[1, 2] = float("nan")  # vehicle 1: non-finite command
    command[4, 0] = float("-inf")  # vehicle 4: non-finite command
    after = step(plant, state, command, config)
    assert after.failed.tolist() == [False, True, True, True, True]
    for name in ("position_w", "velocity_w", "quaternion_wb", "omega_b", "rotor_speed"):
        old, new = getattr(state, name), getattr(after, name)
        assert torch.equal(new[1:], old[1:]), name  # frozen, nothing propagated
        assert torch.isfinite(new[[0, 1, 3, 4]]).all(), name
    # vehicle 0 is unaffected by its neighbours: same result as stepped alone
    alone = step(make_plant(QUADROTOR, 1, dtype=F64), state.index([0]), command[[0]], config)
    assert torch.allclose(after.position_w[0], alone.position_w[0], atol=1e-15, rtol=0)
    # a failed vehicle stays failed and frozen even when its command becomes finite again
    again = step(plant, after, torch.zeros(n, 4, dtype=F64), config)
    assert again.failed.tolist() == [False, True, True, True, True]
    assert torch.equal(again.position_w[1:], state.position_w[1:])


def test_float32_and_float64_agree():
    n = 8
    gen = torch.Generator().manual_seed(3)
    omega = torch.rand(n, 3, generator=gen) - 0.5
    command = torch.rand(n, 4, generator=gen) * torch.tensor([20.0, 0.05, 0.05, 0.005])
    out = {}
    for dtype in (F32, F64):
        plant = make_plant(QUADROTOR, n, dtype=dtype)
        out[dtype] = run(
            plant,
            rest_state(n, dtype, omega=omega, rotor=plant.hover_rotor_speed()),
            command.to(dtype),
            REALISTIC,
            100,
        )
    assert out[F32].position_w.dtype == F32
    assert torch.allclose(out[F32].position_w.double(), out[F64].position_w, atol=1e-4)
    assert torch.allclose(out[F32].quaternion_wb.double(), out[F64].quaternion_wb, atol=1e-5)


# --------------------------------------------------------------------------- integrator accuracy
# An agile open-loop manoeuvre: roll and pitch oscillations of 40-60 deg, a yaw swing and
# varying collective thrust, reaching 3-17 m/s within 3 s. Commands change at 50 Hz (control
# rate) and are held piecewise constant, identically for every step size.
AGILE_N = 4
AGILE_T = 3.0
CONTROL_DT = 0.02


def agile_command(k: int) -> torch.Tensor:
    """(AGILE_N, 4) wrench of control step k (held for 0.02 s)."""
    t = k * CONTROL_DT
    inertia = torch.tensor(QUADROTOR.inertia, dtype=F64)
    i = torch.arange(AGILE_N, dtype=F64)
    w1, w2, w3 = 2 * math.pi * (0.7 + 0.2 * i), 2 * math.pi * (0.9 + 0.15 * i), math.pi
    tilt = 0.35  # a (1 - cos) oscillation of 0..2*tilt rad, about each axis
    mx = inertia[0] * tilt * w1**2 * torch.cos(w1 * t)
    my = inertia[1] * tilt * w2**2 * torch.cos(w2 * t)
    mz = inertia[2] * 0.5 * w3**2 * math.cos(w3 * t) * torch.ones(AGILE_N, dtype=F64)
    thrust = 0.8 * GRAVITY * (1.15 + 0.25 * torch.sin(2 * math.pi * 0.8 * t + i))
    return torch.stack((thrust, mx, my, mz), 1)


def agile_positions(dt: float, model: str = "simple", derivative=None):
    """Positions (AGILE_N, 151, 3) at every control step of the agile manoeuvre, and the
    largest tilt (rad) seen. Uses the package's step unless `derivative` is given (then a
    test-local integrator: 'euler' or 'rk4' on that derivative)."""
    plant = make_plant(QUADROTOR, AGILE_N, dtype=F64)
    state = rest_state(AGILE_N, rotor=plant.hover_rotor_speed())
    config = DynamicsConfig(model=model, dt=dt)
    substeps = round(CONTROL_DT / dt)
    x = torch.cat((state.position_w, state.velocity_w, state.quaternion_wb, state.omega_b), 1)
    positions, max_tilt = [state.position_w], torch.zeros(AGILE_N, dtype=F64)
    for k in range(round(AGILE_T / CONTROL_DT)):
        command = agile_command(k)
        for _ in range(substeps):
            if derivative is None:
                state = step(plant, state, command, config)
                q = state.quaternion_wb
            else:
                x = local_step(x, command, dt, derivative)
                q = x[:, 6:10]
        max_tilt = torch.maximum(max_tilt, torch.acos(quat_to_matrix(q)[:, 2, 2].clamp(-1, 1)))
        positions.append(state.position_w if derivative is None else x[:, :3])
    velocity = state.velocity_w if derivative is None else x[:, 3:6]
    return torch.stack(positions, 1), max_tilt, velocity


def rigid_body_rhs(x: torch.Tensor, wrench: torch.Tensor) -> torch.Tensor:
    """Test-local Newton-Euler equations, written independently of the package:
    p' = v, m v' = R e3 f - m g e3, q' = q (x) (omega, 0) / 2, J omega' = M - omega x J omega."""
    mass, inertia = QUADROTOR.mass, torch.tensor(QUADROTOR.inertia, dtype=x.dtype)
    v, q, w = x[:, 3:6], x[:, 6:10], x[:, 10:13]
    body_z = quat_to_matrix(q)[:, :, 2]
    acc = body_z * wrench[:, :1] / mass - torch.tensor([0.0, 0.0, GRAVITY], dtype=x.dtype)
    qx, qy, qz, qw = q.unbind(1)
    wx, wy, wz = w.unbind(1)
    q_dot = 0.5 * torch.stack(
        (
            qw * wx + qy * wz - qz * wy,
            qw * wy + qz * wx - qx * wz,
            qw * wz + qx * wy - qy * wx,
            -qx * wx - qy * wy - qz * wz,
        ),
        1,
    )
    w_dot = (wrench[:, 1:] - torch.linalg.cross(w, inertia * w)) / inertia
    return torch.cat((v, acc, q_dot, w_dot), 1)


def local_step(x, wrench, dt, method):
    if method == "euler":
        x = x + dt * rigid_body_rhs(x, wrench)
    else:
        k1 = rigid_body_rhs(x, wrench)
        k2 = rigid_body_rhs(x + dt / 2 * k1, wrench)
        k3 = rigid_body_rhs(x + dt / 2 * k2, wrench)
        k4 = rigid_body_rhs(x + dt * k3, wrench)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return torch.cat((x[:, :6], x[:, 6:10] / x[:, 6:10].norm(dim=1, keepdim=True), x[:, 10:]), 1)


@pytest.fixture(scope="module")
def agile_reference():
    """High-accuracy reference: the same commands integrated at dt = 2.5e-3 s in float64 (RK4's
    error there is 4^4 = 256x below that at 10 ms; the order test below confirms the ratio)."""
    return agile_positions(0.0025)


@pytest.fixture(scope="module")
def agile_100hz():
    """The package at its own step, 10 ms."""
    return agile_positions(0.01)


def test_agile_manoeuvre_really_is_agile(agile_reference):
    positions, max_tilt, velocity = agile_reference
    assert (max_tilt > math.radians(40)).all()
    assert (velocity.norm(dim=1) > 3.0).all()


def test_rk4_at_100_hz_stays_within_5_mm_of_the_reference_and_euler_does_not(
    agile_reference, agile_100hz
):
    reference = agile_reference[0]
    rk4 = agile_100hz[0]
    error = (rk4 - reference).norm(dim=2).max()
    assert error < 0.005
    assert error > 1e-8  # (measured 1.5e-6 m: the reference is finer, not the same run)
    # Sensitivity of this test: explicit Euler (test-local, same physics) at 100 Hz misses by
    # far (measured 0.44 m).
    euler = agile_positions(0.01, derivative="euler")[0]
    assert (euler - reference).norm(dim=2).max() > 0.05


def test_package_physics_matches_independent_newton_euler(agile_100hz):
    """The test-local equations integrated by a test-local RK4 at the same 10 ms step reproduce
    the package to 1e-9 m (round-off): the package integrates the physics written down above."""
    local = agile_positions(0.01, derivative="rk4")[0]
    assert (local - agile_100hz[0]).norm(dim=2).max() < 1e-9


def test_rk4_converges_with_fourth_order(agile_reference, agile_100hz):
    """Halving dt cuts the final position error against the reference ~16x (RK4)."""
    reference = agile_reference[0]
    e10 = (agile_100hz[0] - reference)[:, -1].norm(dim=1)
    e5 = (agile_positions(0.005)[0] - reference)[:, -1].norm(dim=1)
    # The reference (dt / 4) is itself off by e10 / 256, so the measured ratio is ~17, not 16.
    ratio = e10 / e5
    assert ((ratio > 11) & (ratio < 20)).all(), ratio


def test_realistic_dynamics_meet_the_accuracy_target():
    """Same manoeuvre, Realistic dynamics (motor lag, speeds evaluated exactly at the RK stage
    times): within 5 mm (measured ~0.7 mm; the fast motor lag, tau = 3 dt, dominates the error)
    of a 2x finer integration, and fourth-order convergence (20 ms -> 10 ms: the error against
    the 5 ms reference shrinks (16^2 - 1) / (16 - 1) = 17x)."""
    fine = agile_positions(0.005, "realistic")[0]
    e10 = (agile_positions(0.01, "realistic")[0] - fine).norm(dim=2)
    assert e10.max() < 0.005
    e20 = (agile_positions(0.02, "realistic")[0] - fine).norm(dim=2)
    ratio = e20[:, -1] / e10[:, -1]
    assert ((ratio > 11) & (ratio < 22)).all(), ratio


# --------------------------------------------------------------------------- end-effector
def test_end_effector_pose_and_twist_match_finite_differences():
    """Aerial manipulator tumbling and translating: the EE position is p + R r with |R r| = 0.16
    m; its velocity and the world angular velocity match central differences of the simulated
    EE position and attitude (dt = 1 ms, so the difference error is ~1e-6)."""
    dt = 0.001
    n = 3
    plant = make_plant(AERIAL_MANIPULATOR, n, dtype=F64)
    omega = torch.tensor([[1.0, -2.0, 0.5], [0.0, 0.0, 3.0], [-2.0, 1.0, -1.0]])
    velocity = torch.tensor([[1.0, 0.0, 0.5], [0.0, -2.0, 0.0], [0.3, 0.3, -1.0]])
    state = rest_state(n, velocity=velocity, omega=omega, yaw=torch.tensor([0.3, -1.0, 2.0]))
    command = torch.tensor([[10.0, 0.01, -0.02, 0.003]], dtype=F64).expand(n, 4)
    config = DynamicsConfig(model="simple", dt=dt)
    offset = plant.ee_offset_b
    states = [state]
    for _ in range(200):
        states.append(step(plant, states[-1], command, config))
    ee = [point_state(s, offset) for s in states]
    for k in (1, 100, 199):
        s, e = states[k], ee[k]
        arm = (e.position_w - s.position_w).norm(dim=1)
        assert torch.allclose(arm, torch.full((n,), 0.16, dtype=F64))
        assert torch.allclose(e.position_w, s.position_w + s.rotation_wb @ offset, atol=1e-15)
        fd_v = (ee[k + 1].position_w - ee[k - 1].position_w) / (2 * dt)
        assert torch.allclose(e.velocity_w, fd_v, atol=2e-5, rtol=0)
        r_dot = (ee[k + 1].rotation_wb - ee[k - 1].rotation_wb) / (2 * dt)
        omega_hat = r_dot @ e.rotation_wb.transpose(1, 2)  # hat(omega_w) = R' R^T
        fd_w = torch.stack((omega_hat[:, 2, 1], omega_hat[:, 0, 2], omega_hat[:, 1, 0]), 1)
        assert torch.allclose(e.omega_w, fd_w, atol=2e-5, rtol=0)
        assert torch.allclose(e.yaw, torch.atan2(e.rotation_wb[:, 1, 0], e.rotation_wb[:, 0, 0]))
    # the quadrotor's tracked point (zero offset) is the COM itself
    com = point_state(states[50], torch.zeros(3, dtype=F64))
    assert torch.equal(com.position_w, states[50].position_w)
    assert torch.equal(com.velocity_w, states[50].velocity_w)


@pytest.mark.parametrize("config", [SIMPLE, REALISTIC], ids=["simple", "realistic"])
def test_substeps_equal_repeated_single_steps(config):
    """step(..., substeps=k) holds the command for k physics steps: the same as k calls, also
    when a vehicle's state turns non-finite half-way (frozen before the offending step)."""
    n = 3
    plant = make_plant(QUADROTOR, n, dtype=F64)
    velocity = torch.tensor([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0], [1e308, 0.0, 0.0]])
    state = rest_state(
        n,
        velocity=velocity,
        omega=torch.tensor([[0.1, -0.2, 0.3]] * n),
        rotor=plant.hover_rotor_speed(),
    )
    command = torch.tensor([[9.0, 0.01, -0.02, 0.003]], dtype=F64).expand(n, 4)
    once = step(plant, state, command, config, substeps=2)
    twice = step(plant, step(plant, state, command, config), command, config)
    for name in ("position_w", "velocity_w", "quaternion_wb", "omega_b", "rotor_speed", "failed"):
        assert torch.allclose(
            getattr(once, name).double(), getattr(twice, name).double(), atol=1e-13, rtol=1e-13
        ), name
    assert once.failed.tolist() == [False, False, True]
