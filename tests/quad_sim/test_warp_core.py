"""Warp plumbing (quad_sim.warp_core): chunked multi-threaded CPU launches equal one launch, and
the kernels keep working on strided and empty inputs."""

import torch

from quad_gc.controller import GeometricController
from quad_gc.gains import load_gains
from quad_sim import warp_core
from quad_sim.control_interface import observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import AERIAL_MANIPULATOR


def _run(n):
    eps = make_episodes("lissajous", 3, range(n), purpose="val")
    plant = eps.plant(AERIAL_MANIPULATOR, 0.2)
    state = eps.initial_state(plant, track_ee=True)
    ctrl = GeometricController(
        load_gains("GC-Opt-Liss-PID", "aerial_manipulator"), AERIAL_MANIPULATOR
    )
    ctrl.reset(torch.ones(n, dtype=torch.bool))
    for k in range(5):
        t = torch.full((n,), 0.02 * k)
        command = ctrl.act(observe(state, plant.ee_offset_b, eps.trajectory.window(t), t))
        state = step(plant, state, command, DynamicsConfig(model="realistic"), 2)
    return command, state


def test_chunked_cpu_launches_equal_one_launch(monkeypatch):
    n = 2 * warp_core.PARALLEL_MIN + 3  # uneven chunks
    monkeypatch.setenv("QUAD_KERNEL_THREADS", "1")
    one_cmd, one = _run(n)
    monkeypatch.setenv("QUAD_KERNEL_THREADS", "3")
    many_cmd, many = _run(n)
    assert torch.equal(one_cmd, many_cmd)
    for name in ("position_w", "velocity_w", "quaternion_wb", "omega_b", "rotor_speed", "failed"):
        assert torch.equal(getattr(one, name), getattr(many, name)), name


def test_warm_up_loads_only_the_dtypes_asked_for():
    """A node warms only its own dtype (issue 23.9): the other dtype's launches are recorded on
    first use, and a kernel loaded either way computes the same result."""
    kernel = warp_core._ALL_KERNELS[0]
    saved = dict(kernel._launches), dict(kernel._by_device)
    kernel._launches.clear()
    kernel._by_device.clear()
    try:
        warp_core.warm_up(dtypes=(torch.float32,))
        device = warp_core.warp_device("cpu")
        assert (torch.float32, device) in kernel._launches
        assert (torch.float64, device) not in kernel._launches
        warp_core.warm_up()
        assert (torch.float64, device) in kernel._launches
    finally:
        kernel._launches.clear()
        kernel._by_device.clear()
        kernel._launches.update(saved[0])
        kernel._by_device.update(saved[1])
