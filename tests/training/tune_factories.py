"""Factories (quad_sim.controller_factory) for the generic tuner's tests: the GC with its gains
as keywords, and one that returns no Controller."""

import torch

from quad_gc.controller import GeometricController
from quad_gc.gains import GainSet


def make_gc(
    vehicle,
    dtype=torch.float32,
    device="cpu",
    *,
    mode="ff",
    kp_xy=10.0,
    kp_z=10.0,
    kv_xy=5.0,
    kv_z=5.0,
    kR_xy=300.0,
    kR_z=5.0,
    kw_xy=50.0,
    kw_z=2.0,
):
    """The geometric controller of one gain set (quad_gc), every gain a keyword."""
    gains = GainSet(
        kp_xy=kp_xy,
        kp_z=kp_z,
        kv_xy=kv_xy,
        kv_z=kv_z,
        kR_xy=kR_xy,
        kR_z=kR_z,
        kw_xy=kw_xy,
        kw_z=kw_z,
        mode=mode,
        vehicle=vehicle.name,
    )
    return GeometricController(gains, vehicle, device=device, dtype=dtype)


def not_a_controller(vehicle, dtype=torch.float32, device="cpu", *, gain=1.0):
    return {"gain": gain}
