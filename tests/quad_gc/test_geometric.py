"""The geometric law: R_d derivatives, closed-loop tracking, hover convergence, modes."""

import math

import pytest
import torch

from quad_eval.rollout import RolloutConfig, rollout
from quad_gc.controller import GeometricController
from quad_gc.gains import GainSet, load_gains
from quad_gc.geometric import MIN_THRUST_ACC, desired_attitude
from quad_gc.reference_derivatives import reference_from_trajectory
from quad_sim.control_interface import observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import EpisodeBatch, make_episodes
from quad_sim.rotation import matrix_to_quat, vee, yaw_of, yaw_to_quat
from quad_sim.state import make_plant, make_state, point_state
from quad_sim.tasks import CONTROL_DT, Trajectory
from quad_sim.vehicles import AERIAL_MANIPULATOR, GRAVITY, QUADROTOR
from tests.quad_gc.analytic_gc import AnalyticReferenceController

MAN = dict(kp_xy=16.0, kp_z=25.0, kv_xy=8.0, kv_z=10.0, kR_xy=400.0, kR_z=9.0, kw_xy=40.0, kw_z=6.0)


def smooth_lissajous(n=4, dtype=torch.float64, scale=1.0):
    """Feasible Lissajous goals (no saturation): A <= 1 m, w <= 1.5 rad/s, yaw A 0.5 rad."""
    g = torch.Generator().manual_seed(3)
    u = torch.rand(n, 4, 4, generator=g, dtype=torch.float64)
    amp = scale * torch.cat((0.5 + 0.5 * u[:, 0, :3], 0.5 * u[:, 0, 3:]), 1)
    freq = torch.cat((0.8 + 0.7 * u[:, 1, :3], 0.5 + 0.5 * u[:, 1, 3:]), 1)
    phase = (u[:, 2] - 0.5) * 2 * math.pi
    offset = (u[:, 3] - 0.5) * 2
    return Trajectory(*(x.to(dtype) for x in (amp, freq, phase, offset)))


def episodes_for(traj, position_offset=None, yaw=None, task="lissajous"):
    n = traj.amplitude.shape[0]
    z = torch.zeros(n, 3, dtype=traj.amplitude.dtype)
    return EpisodeBatch(
        task=task,
        seed=0,
        purpose="eval",
        indices=torch.arange(n),
        trajectory=traj,
        position_offset=z if position_offset is None else position_offset,
        velocity_offset=z.clone(),
        yaw=traj.at(0.0)[:, 3].clone() if yaw is None else yaw,
        omega_b=z.clone(),
        dr_unit=torch.zeros(n, 5, dtype=z.dtype),
    )


def rd_of(traj, t, ee=None):
    ref = reference_from_trajectory(traj, t, ee)
    e3 = torch.tensor([0.0, 0.0, GRAVITY], dtype=ref.position.dtype)
    force = (
        QUADROTOR.mass * (ref.acceleration + e3),
        QUADROTOR.mass * ref.jerk,
        QUADROTOR.mass * ref.snap,
    )
    return desired_attitude(force, (ref.yaw, ref.yaw_rate, ref.yaw_acc))


EE = torch.tensor(AERIAL_MANIPULATOR.ee_offset, dtype=torch.float64)


@pytest.mark.parametrize("ee", [None, EE])
def test_omega_d_and_its_rate_match_finite_differences_of_r_d(ee):
    """SPEC check: hat(w_d) = R_d^T dR_d/dt and dw_d = d/dt w_d, along 64 SPEC Lissajous
    references at 3 times (central differences, h = 1e-5 s, float64), where the desired thrust
    is in the upper hemisphere (steeper descents are clamped, see MIN_THRUST_ACC)."""
    traj = make_episodes("lissajous", 5, range(64), dtype=torch.float64).trajectory
    h = 1e-5
    for t in (0.0, 1.37, 6.1):
        rot, omega, domega = rd_of(traj, t, ee)
        rp, wp, _ = rd_of(traj, t + h, ee)
        rm, wm, _ = rd_of(traj, t - h, ee)
        ok = reference_from_trajectory(traj, t, ee).acceleration[:, 2] > MIN_THRUST_ACC - GRAVITY
        assert ok.sum() > 40
        omega_fd = vee(rot.transpose(1, 2) @ ((rp - rm) / (2 * h)))[ok]
        domega_fd = ((wp - wm) / (2 * h))[ok]
        omega, domega, rot = omega[ok], domega[ok], rot[ok]
        assert torch.allclose(rot.transpose(1, 2) @ rot, torch.eye(3, dtype=rot.dtype), atol=1e-12)
        assert (omega_fd - omega).abs().max() < 1e-6 * (1 + omega.abs().max())
        assert (domega_fd - domega).abs().max() < 1e-5 * (1 + domega.abs().max())


def closed_loop_attitude_derivatives(ff_derivatives, h, duration=1.0):
    """Fly GC-Man (mode ff, analytic reference) from an offset start (0.3 m, 0.3 m/s, 0.2 rad of
    yaw off the reference) with the law evaluated at every physics step h (s), float64. Returns
    the relative errors of the controller's w_d and dw_d against central differences of its
    own R_d(t) along the closed loop: hat(w_d) = R_d^T dR_d/dt, dw_d = d/dt w_d."""
    n, dtype = 4, torch.float64
    traj = smooth_lissajous(n)
    plant = make_plant(QUADROTOR, n, dtype=dtype)
    g = traj.derivatives(0.0, 1)
    state = make_state(
        g[:, 0, :3] + torch.tensor([0.3, -0.2, 0.25], dtype=dtype),
        g[:, 1, :3] + torch.tensor([-0.3, 0.2, 0.1], dtype=dtype),
        yaw_to_quat(g[:, 0, 3] + 0.2),
        torch.zeros(n, 3, dtype=dtype),
        plant.hover_rotor_speed(),
    )
    gains = GainSet(**MAN, mode="ff", vehicle="quadrotor", ff_derivatives=ff_derivatives)
    ctrl = AnalyticReferenceController(gains, QUADROTOR, traj, dtype=dtype, control_dt=h)
    ctrl.reset(torch.ones(n, dtype=torch.bool))
    cfg = DynamicsConfig(dt=h)
    r_d, omega_d, domega_d = [], [], []
    for k in range(round(duration / h)):
        t = torch.full((n,), k * h, dtype=dtype)
        out = ctrl.evaluate(observe(state, plant.ee_offset_b, traj.window(t, 10, h), t))
        assert (out.wrench[:, 0] < plant.max_thrust).all() and (out.wrench[:, 0] > 0).all()
        r_d.append(out.r_d)
        omega_d.append(out.omega_d)
        domega_d.append(out.domega_d)
        state = step(plant, state, out.wrench, cfg)
    r_d, omega_d, domega_d = (torch.stack(x) for x in (r_d, omega_d, domega_d))
    omega_fd = vee(r_d[1:-1].transpose(-1, -2) @ (r_d[2:] - r_d[:-2]) / (2 * h))
    domega_fd = (omega_fd[2:] - omega_fd[:-2]) / (2 * h)
    err_w = (omega_fd - omega_d[1:-1]).abs().max() / omega_d.abs().max()
    err_dw = (domega_fd - domega_d[2:-2]).abs().max() / domega_d.abs().max()
    return float(err_w), float(err_dw)


def test_full_feedforward_omega_d_matches_its_own_r_d_along_the_closed_loop():
    """SPEC check along closed-loop trajectories, not only along the reference: with the
    feedback terms' derivatives (ff_derivatives 'full'), w_d and dw_d match finite differences of
    the R_d(t) the controller actually commands; the mismatch is the O(h) zero-order hold of the
    command (it halves with h). The reference-only variant misses by more than 30x the size of
    its own w_d (it ignores that f_d moves with e_p and e_v)."""
    w1, dw1 = closed_loop_attitude_derivatives("full", 1e-3)
    w2, dw2 = closed_loop_attitude_derivatives("full", 5e-4)
    assert w1 < 1e-2 and dw1 < 2e-2, (w1, dw1)
    assert w2 == pytest.approx(w1 / 2, rel=0.1) and dw2 == pytest.approx(dw1 / 2, rel=0.1)
    w_ref, dw_ref = closed_loop_attitude_derivatives("reference", 1e-3, duration=0.3)
    assert w_ref > 30 and dw_ref > 100, (w_ref, dw_ref)


def test_r_d_is_yaw_then_tilt():
    """Body z of R_d is the thrust direction; with no tilt its heading is psi_d exactly."""
    traj = smooth_lissajous(8)
    rot, _, _ = rd_of(traj, 0.7)
    ref = reference_from_trajectory(traj, 0.7)
    f = ref.acceleration + torch.tensor([0.0, 0.0, GRAVITY], dtype=torch.float64)
    assert torch.allclose(rot[:, :, 2], f / f.norm(dim=1, keepdim=True), atol=1e-12)
    z = torch.zeros(3, 4, dtype=torch.float64)
    hover = Trajectory(
        z,
        torch.ones_like(z),
        z,
        torch.tensor([[0, 0, 1, 0.3], [1, 2, 3, -2.0], [0, 0, 0, 3.1]], dtype=torch.float64),
    )
    rot, omega, domega = rd_of(hover, 0.0)
    assert torch.allclose(yaw_of(rot), hover.offset[:, 3], atol=1e-12)
    assert omega.abs().max() < 1e-12 and domega.abs().max() < 1e-12


def closed_loop_from_perfect_state(vehicle, traj, mode="ff", analytic=True, steps=500):
    """Start exactly on the reference (R = R_d, w = w_d); return max |pos err| of the tracked
    point and max |e_R| against R_d(t) over the run. Float64, GC-Man gains, no saturation."""
    dtype = torch.float64
    plant = make_plant(vehicle, traj.amplitude.shape[0], dtype=dtype)
    ee = torch.tensor(vehicle.ee_offset, dtype=dtype)
    ee_arg = ee if vehicle.is_manipulator else None
    ref = reference_from_trajectory(traj, 0.0, ee_arg)
    rot, omega, _ = rd_of(traj, 0.0, ee_arg)
    state = make_state(
        ref.position, ref.velocity, matrix_to_quat(rot), omega, plant.hover_rotor_speed()
    )
    gains = GainSet(**MAN, mode=mode, vehicle=vehicle.name)
    ctrl = (
        AnalyticReferenceController(gains, vehicle, traj, dtype=dtype)
        if analytic
        else GeometricController(gains, vehicle, dtype=dtype)
    )
    ctrl.reset(torch.ones(plant.num, dtype=torch.bool))
    cfg = DynamicsConfig()
    worst_p, worst_y = 0.0, 0.0
    for k in range(steps):
        t = torch.full((plant.num,), k * CONTROL_DT, dtype=dtype)
        cmd = ctrl.act(observe(state, plant.ee_offset_b, traj.window(t), t))
        assert cmd[:, 1:3].abs().max() < 0.5 and cmd[:, 3].abs().max() < 0.025  # unsaturated
        for _ in range(2):
            state = step(plant, state, cmd, cfg)
        after = traj.window(t + CONTROL_DT, 0)
        point = point_state(state, ee)
        worst_p = max(worst_p, float((point.position_w - after.position).norm(dim=1).max()))
        # Attitude error against R_d(t): the yaw-then-tilt heading of R_d itself differs from
        # psi_d by O(tilt^2) (yaw is applied before the tilt), which is not a tracking error.
        r_d, _, _ = rd_of(traj, t + CONTROL_DT, ee_arg)
        e_r = 0.5 * vee(
            r_d.transpose(1, 2) @ state.rotation_wb - state.rotation_wb.transpose(1, 2) @ r_d
        )
        worst_y = max(worst_y, float(e_r.norm(dim=1).max()))
    return worst_p, worst_y


def test_perfect_initial_conditions_track_a_smooth_lissajous_with_near_zero_error():
    """Catches a wrong sign or a missing feedforward term: from the exact reference state the
    only error source is the 50 Hz zero-order hold of the command. Bound: 2 mm and
    |e_R| < 2 mrad."""
    worst_p, worst_y = closed_loop_from_perfect_state(QUADROTOR, smooth_lissajous(4))
    assert worst_p < 2e-3, worst_p
    assert worst_y < 2e-3, worst_y


def test_ff_tracks_feasible_lissajous_and_beats_none():
    """Horizon feedforward (the 11 samples) vs none, from perfect initial conditions, float64:
    ff stays within 5 mm; none lags by centimetres."""
    traj = smooth_lissajous(4)
    ff_p, _ = closed_loop_from_perfect_state(QUADROTOR, traj, "ff", analytic=False, steps=200)
    none_p, _ = closed_loop_from_perfect_state(QUADROTOR, traj, "none", analytic=False, steps=200)
    assert ff_p < 5e-3, ff_p
    assert none_p > 5 * ff_p, (ff_p, none_p)


def test_manipulator_ee_tracks_via_com_reference():
    """The EE reference converted to a COM reference (yaw-only rotation): from perfect initial
    conditions the EE error is set by the ignored tilt (|r| (1 - cos), |r| sin) only."""
    worst_p, _ = closed_loop_from_perfect_state(
        AERIAL_MANIPULATOR, smooth_lissajous(4, scale=0.3), steps=250
    )
    assert worst_p < 0.03, worst_p


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_hover_from_2m_offset_converges_below_1mm_and_1mrad(dtype):
    goal = torch.tensor([[0.5, -1.0, 1.0, 0.4], [0.0, 0.0, 0.0, -2.5]], dtype=dtype)
    traj = Trajectory(torch.zeros_like(goal), torch.ones_like(goal), torch.zeros_like(goal), goal)
    offset = torch.tensor([[2.0, 0.0, 0.0], [-1.2, 1.2, -1.2]], dtype=dtype)
    eps = episodes_for(
        traj, position_offset=offset, yaw=torch.tensor([-2.0, 0.6], dtype=dtype), task="hover"
    )
    gains = GainSet(**MAN, mode="ff", vehicle="quadrotor")
    res = rollout(
        GeometricController(gains, QUADROTOR, dtype=dtype),
        eps,
        RolloutConfig(vehicle=QUADROTOR, keep_history=True),
    )
    final = res.metrics.error_history[:, -1]
    assert not res.metrics.failed.any()
    assert final[:, 0].max() < 1e-3, final
    assert final[:, 1].max() < 1e-3, final


def test_pid_removes_the_steady_state_error_of_a_mass_mismatch_that_none_leaves():
    goal = torch.tensor([[0.0, 0.0, 1.0, 0.0]] * 2)
    traj = Trajectory(torch.zeros_like(goal), torch.ones_like(goal), torch.zeros_like(goal), goal)
    eps = episodes_for(traj, position_offset=torch.zeros(2, 3), yaw=torch.zeros(2), task="hover")
    mass_only = torch.tensor([[1.0, 0, 0, 0, 0], [-1.0, 0, 0, 0, 0]])
    eps = EpisodeBatch(**{**eps.__dict__, "dr_unit": mass_only})
    cfg = RolloutConfig(vehicle=QUADROTOR, dr_level=0.2, keep_history=True)  # mass x1.2, x0.8
    none = GainSet(**MAN, mode="none", vehicle="quadrotor")
    pid = GainSet(**MAN, ki_xy=10.0, ki_z=20.0, mode="pid", vehicle="quadrotor")
    e_none = rollout(GeometricController(none, QUADROTOR), eps, cfg).metrics.error_history[:, -1, 0]
    e_pid = rollout(GeometricController(pid, QUADROTOR), eps, cfg).metrics.error_history[:, -1, 0]
    expected = 0.2 * GRAVITY / MAN["kp_z"]  # (m / m_nom - 1) g / kp_z, about 78 mm
    assert torch.allclose(e_none, torch.full_like(e_none, expected), rtol=0.3), e_none
    assert e_pid.max() < 1e-3, e_pid


PID = dict(MAN, ki_xy=10.0, ki_z=20.0, mode="pid", vehicle="quadrotor")
AUTHORS = dict(PID, ki_R_xy=100.0, ki_R_z=5.0, pid_style="authors")
"""The authors' attitude integral: ki_R < kw kR (16000 roll/pitch, 54 yaw) keeps it stable."""


def _hover_under_torque(gains, torque, steps):
    """Hover at the origin from rest, a constant body torque (N m) added to every command:
    (final state, final law output) of a float64 closed loop of `steps` control steps."""
    dtype = torch.float64
    plant = make_plant(QUADROTOR, 1, dtype=dtype)
    z = torch.zeros(1, 4, dtype=dtype)
    traj = Trajectory(z, torch.ones_like(z), z, z)
    state = make_state(
        torch.zeros(1, 3, dtype=dtype),
        torch.zeros(1, 3, dtype=dtype),
        yaw_to_quat(torch.zeros(1, dtype=dtype)),
        torch.zeros(1, 3, dtype=dtype),
    )
    ctrl = GeometricController(GainSet(**gains), QUADROTOR, dtype=dtype)
    ctrl.reset(torch.ones(1, dtype=torch.bool))
    disturbance = torch.tensor([[0.0, *torque]], dtype=dtype)
    for k in range(steps):
        t = torch.full((1,), k * CONTROL_DT, dtype=dtype)
        out = ctrl.evaluate(observe(state, plant.ee_offset_b, traj.window(t), t))
        state = step(plant, state, out.wrench + disturbance, DynamicsConfig(), 2)
    return state, out


def test_authors_pid_removes_the_steady_attitude_offset_of_a_torque_that_the_project_pid_leaves():
    """Issue 22.2: under a constant body torque d (an unmodelled COM offset) the project's PID
    (position integral only) settles with e_R = d / (J K_R) per axis, its position integral
    tilting R_d so that the vehicle hovers level; the authors' attitude integral drives e_R to 0.
    Both hold the position (the project's integral, the authors' too)."""
    torque = (0.02, 0.0, 0.002)  # N m: roll and yaw, ~4 % and 8 % of the limits
    j, kr = QUADROTOR.inertia, (MAN["kR_xy"], MAN["kR_xy"], MAN["kR_z"])
    expected = torch.tensor([torque[k] / (j[k] * kr[k]) for k in range(3)], dtype=torch.float64)
    s_p, o_p = _hover_under_torque(PID, torque, 1000)
    s_a, o_a = _hover_under_torque(AUTHORS, torque, 1000)
    assert torch.allclose(o_p.e_r[0], expected, rtol=0.02, atol=1e-5), (o_p.e_r, expected)
    assert expected[0] > 0.016 and expected[2] > 0.048  # 0.93 and 2.8 degrees
    assert o_a.e_r.abs().max() < 0.01 * expected.max(), o_a.e_r  # < 0.03 deg
    assert s_p.position_w.abs().max() < 1e-3 and s_a.position_w.abs().max() < 1e-3
    assert abs(yaw_of(s_p.rotation_wb).item()) > 0.04 > 1e-3 > abs(yaw_of(s_a.rotation_wb))
    # the authors' attitude integral holds the torque: J K_iR int(e_R) = d (to 1 % of d)
    ki_r = torch.tensor([AUTHORS["ki_R_xy"]] * 2 + [AUTHORS["ki_R_z"]], dtype=torch.float64)
    held = torch.tensor(j, dtype=torch.float64) * ki_r * o_a.integral_r[0]
    assert torch.allclose(held, torch.tensor(torque, dtype=torch.float64), atol=2e-4), held


def test_without_anti_windup_the_authors_integrals_keep_growing_under_saturation():
    """Issue 22.2: a vehicle held 1 m from its goal, rolled 0.5 rad (the moment saturated at
    its limit): the project's position integral stops at |K_i int| = 0.5 g, the authors' grows
    by e_p dt every step from t = 0, and so does its attitude integral."""
    dtype = torch.float64
    plant = make_plant(QUADROTOR, 1, dtype=dtype)
    goal = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=dtype)
    z = torch.zeros_like(goal)
    traj = Trajectory(z, torch.ones_like(goal), z, goal)
    roll = torch.tensor([[math.sin(0.25), 0.0, 0.0, math.cos(0.25)]], dtype=dtype)
    state = make_state(
        torch.zeros(1, 3, dtype=dtype),
        torch.zeros(1, 3, dtype=dtype),
        roll,
        torch.zeros(1, 3, dtype=dtype),
    )
    t = torch.zeros(1, dtype=dtype)
    obs = observe(state, plant.ee_offset_b, traj.window(t), t)
    norms = {}
    for name, gains in (("project", PID), ("authors", AUTHORS)):
        ctrl = GeometricController(GainSet(**gains), QUADROTOR, dtype=dtype)
        ctrl.reset(torch.ones(1, dtype=torch.bool))
        history = []
        for _ in range(200):
            wrench = ctrl.act(obs)
            history.append(ctrl.integral[0].clone())
        norms[name] = torch.stack(history)
        assert wrench[0, 1].abs() == QUADROTOR.moment_limits[0]  # saturated roll moment
    project, authors = norms["project"], norms["authors"]
    limit = 0.5 * GRAVITY / PID["ki_xy"]
    assert torch.allclose(project[-1, 0], torch.tensor(-limit, dtype=dtype))
    assert torch.allclose(authors[:, 0], -CONTROL_DT * torch.arange(1, 201, dtype=dtype))
    assert authors[-1, 0] < -8 * limit  # |K_i int| = 4 g
    assert not project[:, 3:].any()  # no attitude integral
    grow = authors[:, 3].abs()
    assert (grow[1:] > grow[:-1]).all() and grow[-1] > 1.0, grow[-1]


def test_float32_and_float64_agree():
    traj64 = smooth_lissajous(16)
    traj32 = Trajectory(
        *(x.float() for x in (traj64.amplitude, traj64.frequency, traj64.phase, traj64.offset))
    )
    gains = load_gains("GC-Man", "quadrotor")
    out = []
    for traj, dtype in ((traj32, torch.float32), (traj64, torch.float64)):
        eps = episodes_for(traj, position_offset=torch.full((16, 3), 0.3, dtype=dtype))
        res = rollout(
            GeometricController(gains, QUADROTOR, dtype=dtype),
            eps,
            RolloutConfig(vehicle=QUADROTOR, steps=50),
        )
        out.append(res.metrics.reward.double())
    assert torch.allclose(out[0], out[1], atol=1e-2)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
def test_cuda_matches_cpu():
    traj = smooth_lissajous(8)
    gains = load_gains("GC-Man", "quadrotor")
    rewards = []
    for device in ("cpu", "cuda"):
        t = Trajectory(
            *(x.to(device) for x in (traj.amplitude, traj.frequency, traj.phase, traj.offset))
        )
        eps = episodes_for(
            t, position_offset=torch.full((8, 3), 0.3, dtype=torch.float64, device=device)
        )
        eps = EpisodeBatch(
            **{
                **eps.__dict__,
                **{
                    k: getattr(eps, k).to(device)
                    for k in ("indices", "velocity_offset", "yaw", "omega_b", "dr_unit")
                },
            }
        )
        ctrl = GeometricController(gains, QUADROTOR, device=device, dtype=torch.float64)
        rewards.append(
            rollout(ctrl, eps, RolloutConfig(vehicle=QUADROTOR, steps=100)).metrics.reward.cpu()
        )
    assert torch.allclose(rewards[0], rewards[1], atol=1e-6)
