"""The GC kernels (quad_gc.geometric, quad_gc.reference_derivatives, quad_gc.controller) against
the eager-torch oracle (tests/oracle): one law evaluation on random states, and 500 closed-loop
steps in float64 (<= 1e-9 relative) for every mode, both ff_derivatives, both PID styles,
per-vehicle gains and the aerial manipulator."""

import dataclasses

import pytest
import torch

from quad_gc import geometric
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import GainSet, load_gains
from quad_gc.reference_derivatives import reference_from_window
from quad_sim.control_interface import observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import make_episodes
from quad_sim.state import make_plant, make_state
from quad_sim.tasks import ReferenceWindow
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR
from tests.oracle import gc_controller_torch as oracle_ctrl
from tests.oracle import geometric_torch as oracle_law
from tests.oracle import reference_torch as oracle_ref
from tests.oracle.compare import relative_error

F64 = torch.float64


def _random_case(n, dtype, seed=0):
    g = torch.Generator().manual_seed(seed)

    def rnd(*shape, s=1.0):
        return (s * torch.randn(*shape, generator=g, dtype=F64)).to(dtype)

    state = make_state(rnd(n, 3, s=2.0), rnd(n, 3), rnd(n, 4), rnd(n, 3))
    base = rnd(n, 1, 4, s=2.0)
    drift = rnd(n, 1, 4, s=0.3) * torch.arange(11, dtype=F64).to(dtype)[None, :, None]
    window = ReferenceWindow(base + drift + rnd(n, 11, 4, s=0.01), rnd(n, 4))
    return state, window, rnd(n, 3, s=0.3)


@pytest.mark.parametrize("mode", ["ff", "none", "pid"])
@pytest.mark.parametrize("ee", [False, True])
def test_reference_from_window_matches_the_oracle(mode, ee):
    _, window, _ = _random_case(64, F64)
    offset = torch.tensor(AERIAL_MANIPULATOR.ee_offset, dtype=F64) if ee else None
    a = reference_from_window(window, mode, offset)
    b = oracle_ref.reference_from_window(window, mode, offset)
    for name in (
        "position",
        "velocity",
        "acceleration",
        "jerk",
        "snap",
        "yaw",
        "yaw_rate",
        "yaw_acc",
    ):
        assert relative_error(getattr(a, name), getattr(b, name)) <= 1e-12, name


def _law_args(state, window, integral, gt, ff_derivatives) -> tuple:
    """The arguments of geometric_law (and of the oracle's, but for its GainTensors) on the
    quadrotor, float64, the reference of WINDOW with feedforward."""
    ref = oracle_ref.reference_from_window(window, "ff")
    plant = make_plant(QUADROTOR, 1, dtype=F64)
    inertia = torch.tensor(QUADROTOR.inertia, dtype=F64)
    return (
        state.rotation_wb,
        state.position_w,
        state.velocity_w,
        state.omega_b,
        ref,
        integral,
        gt,
        QUADROTOR.mass,
        inertia,
        plant,
        ff_derivatives,
    )


@pytest.mark.parametrize("ff_derivatives", ["full", "reference", "zero"])
@pytest.mark.parametrize("per_vehicle", [False, True])
def test_one_law_evaluation_matches_the_oracle(ff_derivatives, per_vehicle):
    n = 64
    state, window, integral = _random_case(n, F64, seed=1)
    gains = load_gains("GC-Opt-Liss-PID", "aerial_manipulator")
    sets = [gains] * n if per_vehicle else gains
    gt = gain_tensors(sets, dtype=F64)
    if per_vehicle:  # a different set for every vehicle, as in batched tuning
        gt = geometric.GainTensors(
            *(
                t * (0.5 + torch.rand(n, 1, dtype=F64, generator=torch.Generator().manual_seed(k)))
                for k, t in enumerate((gt.kp, gt.kv, gt.kR, gt.kw, gt.ki))
            )
        )
    args = _law_args(state, window, integral, gt, ff_derivatives)
    a = geometric.geometric_law(*args)
    b = oracle_law.geometric_law(
        *args[:6], oracle_law.GainTensors(*gt.__dict__.values()), *args[7:]
    )
    for name in ("wrench", "r_d", "e_r", "omega_d", "domega_d"):
        assert relative_error(getattr(a, name), getattr(b, name)) <= 1e-12, name
    if ff_derivatives == "zero":  # the authors' None: no rate feedforward, R_d unchanged
        assert torch.count_nonzero(a.omega_d) == 0 and torch.count_nonzero(a.domega_d) == 0
        full = geometric.geometric_law(*args[:-1], "full")
        assert relative_error(a.r_d, full.r_d) <= 1e-15 and full.omega_d.abs().max() > 0.1


@pytest.mark.parametrize("ff_derivatives", ["full", "reference", "zero"])
@pytest.mark.parametrize("per_vehicle", [False, True])
def test_one_law_evaluation_of_the_authors_pid_matches_the_oracle(ff_derivatives, per_vehicle):
    """Issue 22.2: the authors' PID (unlimited position integral, attitude integral advanced by
    e_R dt inside the law) against the oracle, with integrals far beyond the project's limit."""
    n = 64
    state, window, integral = _random_case(n, F64, seed=4)
    integral = 30.0 * integral  # |K_i int| up to ~20 g: beyond any limit
    integral_r = 0.1 * torch.randn(n, 3, generator=torch.Generator().manual_seed(5), dtype=F64)
    gains = GainSet(
        **load_gains("GC-Opt-Liss-PID", "aerial_manipulator").values(),
        ki_R_xy=400.0,
        ki_R_z=8.0,
        mode="pid",
        pid_style="authors",
        vehicle="aerial_manipulator",
    )
    gt = gain_tensors([gains] * n if per_vehicle else gains, dtype=F64)
    if per_vehicle:
        gt = geometric.GainTensors(
            *(
                t * (0.5 + torch.rand(n, 1, dtype=F64, generator=torch.Generator().manual_seed(k)))
                for k, t in enumerate(gt.__dict__.values())
            )
        )
    args = _law_args(state, window, integral, gt, ff_derivatives)
    a = geometric.geometric_law(*args, integral_r, "authors", 0.02)
    b = oracle_law.geometric_law(
        *args[:6],
        oracle_law.GainTensors(*gt.__dict__.values()),
        *args[7:],
        integral_r,
        "authors",
        0.02,
    )
    for name in ("wrench", "r_d", "e_r", "omega_d", "domega_d", "integral_r"):
        assert relative_error(getattr(a, name), getattr(b, name)) <= 1e-12, name
    assert torch.allclose(a.integral_r, integral_r + 0.02 * a.e_r, rtol=0, atol=1e-15)
    project = geometric.geometric_law(*args, integral_r, "project", 0.02)
    assert (project.wrench - a.wrench).abs().max() > 1e-2  # the styles differ here
    assert torch.equal(project.integral_r, integral_r)


def test_desired_attitude_matches_the_oracle():
    state, window, _ = _random_case(32, F64, seed=2)
    g = torch.Generator().manual_seed(3)
    force = tuple(torch.randn(32, 3, generator=g, dtype=F64) * s for s in (8.0, 3.0, 10.0))
    yaw = tuple(torch.randn(32, generator=g, dtype=F64) for _ in range(3))
    for x, y in zip(
        geometric.desired_attitude(force, yaw), oracle_law.desired_attitude(force, yaw), strict=True
    ):
        assert relative_error(x, y) <= 1e-12


CASES = [
    ("GC-Opt-Liss-FF", "quadrotor", "full"),
    ("GC-Opt-Liss-FF", "quadrotor", "reference"),
    ("GC-Man", "quadrotor", "full"),
    ("GC-Opt-Liss-FF", "aerial_manipulator", "full"),
    ("GC-Opt-Liss-None", "aerial_manipulator", "full"),
    ("GC-Opt-Liss-None", "aerial_manipulator", "zero"),  # the authors' None rates
    ("GC-Opt-Liss-PID", "aerial_manipulator", "full"),
    ("GC-Opt-Hover-PID", "aerial_manipulator", "full"),
    ("authors:GC-Opt-Liss-PID", "aerial_manipulator", "full"),  # the authors' PID (22.2)
    ("authors:GC-Opt-Hover-PID", "aerial_manipulator", "full"),
    ("GC-Opt-Liss-PID-Authors", "aerial_manipulator", "full"),
    ("GC-Opt-Hover-PID-Authors", "aerial_manipulator", "full"),
]


def _case_gains(name, vehicle_name):
    """A shipped set, or 'authors:NAME': NAME's gains in the authors' PID with attitude-integral
    gains ki_R_xy = 0.02 kw_xy kR_xy, ki_R_z = 0.02 kw_z kR_z (well inside kw kR)."""
    if not name.startswith("authors:"):
        return load_gains(name, vehicle_name)
    g = load_gains(name.removeprefix("authors:"), vehicle_name)
    return dataclasses.replace(
        g,
        pid_style="authors",
        ki_R_xy=0.02 * g.kw_xy * g.kR_xy,
        ki_R_z=0.02 * g.kw_z * g.kR_z,
        name=name,
    )


@pytest.mark.parametrize("name,vehicle_name,ffd", CASES)
def test_closed_loop_500_steps_matches_the_oracle_in_float64(name, vehicle_name, ffd):
    """Kernels (dynamics + GC) vs the eager-torch oracle (dynamics + GC), 500 control steps of
    episodes of the set's own task (Liss / Hover) on a 20 % DR plant: <= 1e-9 relative in the
    wrench and the state. (Out of its task a set can fly a chaotic bang-bang loop, e.g.
    GC-Opt-Hover-PID on Lissajous val episode 5, where any rounding difference grows from 1e-16
    to ~3e-9 in 500 steps: that measures the chaos, not the implementation.)"""
    from tests.oracle import dynamics_torch as oracle_dyn

    vehicle = QUADROTOR if vehicle_name == "quadrotor" else AERIAL_MANIPULATOR
    gains = _case_gains(name, vehicle_name)
    task = "hover" if "-Hover-" in name else "lissajous"
    eps = make_episodes(task, 0, range(8), purpose="val", dtype=F64)
    plant = eps.plant(vehicle, 0.2)
    state = ref_state = eps.initial_state(plant, track_ee=vehicle.is_manipulator)
    ctrl = GeometricController(gains, vehicle, dtype=F64, ff_derivatives=ffd)
    oracle = oracle_ctrl.GeometricController(gains, vehicle, dtype=F64, ff_derivatives=ffd)
    mask = torch.ones(8, dtype=torch.bool)
    ctrl.reset(mask)
    oracle.reset(mask)
    dyn = DynamicsConfig()
    worst = 0.0
    for k in range(500):
        t = torch.full((8,), k * 0.02, dtype=F64)
        window = eps.trajectory.window(t)
        a = ctrl.act(observe(state, plant.ee_offset_b, window, t))
        b = oracle.act(observe(ref_state, plant.ee_offset_b, window, t))
        worst = max(worst, relative_error(a, b))
        state = step(plant, state, a, dyn, 2)
        ref_state = oracle_dyn.step(plant, ref_state, b, dyn, 2)
        worst = max(
            worst,
            relative_error(state.position_w, ref_state.position_w),
            relative_error(state.quaternion_wb, ref_state.quaternion_wb),
        )
    assert not state.failed.any()
    assert worst <= 1e-9


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
def test_cuda_control_step_matches_cpu():
    """The same kernels on CUDA (torch tensors on the GPU) give the CPU result in float64."""
    gains = load_gains("GC-Opt-Liss-PID", "aerial_manipulator")
    results = []
    for device in ("cpu", "cuda"):
        eps = make_episodes("lissajous", 0, range(256), purpose="val", device=device, dtype=F64)
        plant = eps.plant(AERIAL_MANIPULATOR, 0.2)
        state = eps.initial_state(plant, track_ee=True)
        ctrl = GeometricController(gains, AERIAL_MANIPULATOR, device=device, dtype=F64)
        ctrl.reset(torch.ones(256, dtype=torch.bool, device=device))
        for k in range(50):
            t = torch.full((256,), 0.02 * k, dtype=F64, device=device)
            command = ctrl.act(observe(state, plant.ee_offset_b, eps.trajectory.window(t), t))
            state = step(plant, state, command, DynamicsConfig(model="realistic"), 2)
        results.append((command.cpu(), state.position_w.cpu()))
    assert relative_error(results[1][0], results[0][0]) <= 1e-9
    assert relative_error(results[1][1], results[0][1]) <= 1e-9
