"""One factory for every controller a comparison runs (batched rollouts, CLI, benchmark).

    build_controller('gc', 'GC-Opt-Liss-FF', vehicle)        # shipped gain set by NAME
    build_controller('gc', 'path/to/gains.yaml', vehicle)    # or a gains file
    build_controller('rl', 'RL-Opt-Liss-FF_quadrotor', vehicle)  # shipped policy NAME or .pt file
    build_controller('factory', 'examples.cascaded_pid:make_controller', vehicle)
    build_controller('factory', 'examples.cascaded_pid:make_controller=PID.yaml', vehicle)
    build_controller('factory', 'PID.yaml', vehicle)  # a parameter file naming its factory

The GC's reference mode (ff | none | pid) comes from the gains file. Shipped names are looked up
in the installed share directory of quad_gc (ament index) and then in the source tree
(quad_gc.gains.find_gains). A factory's source and parameter file are those of
quad_sim.controller_factory (parse_source)."""

import torch

from quad_sim.control_interface import Controller
from quad_sim.vehicles import VehicleParams

KINDS = ("gc", "rl", "factory")


def build_controller(
    kind: str, source: str, vehicle: VehicleParams, *, device="cpu", dtype=torch.float32, **options
) -> Controller:
    """A batched Controller of `kind` from `source` (gain-set / policy NAME or file, factory
    source).

    options are passed to the controller (GC: reference_point, ff_derivatives, ...; a factory:
    params that override its parameter file's)."""
    if kind == "gc":
        from quad_gc.controller import GeometricController
        from quad_gc.gains import load_gains

        gains = load_gains(source, vehicle.name)
        return GeometricController(gains, vehicle, device=device, dtype=dtype, **options)
    if kind == "rl":
        # options: mode ('ff'|'none') / point ('ee'|'com') to assert what the policy observes
        from quad_rl.controller import PolicyController

        return PolicyController(source, vehicle, device=device, dtype=dtype, **options)
    if kind == "factory":
        from quad_sim.controller_factory import build_factory_controller, resolve_source

        spec, params, _ = resolve_source(source)
        return build_factory_controller(
            spec, vehicle, dtype, device=device, params=params | options
        )
    raise ValueError(f"unknown controller kind '{kind}': use one of {KINDS}")
