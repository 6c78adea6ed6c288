"""One factory for every controller a comparison runs (batched rollouts, CLI, benchmark).

    build_controller('gc', 'GC-Opt-Liss-FF', vehicle)        # shipped gain set by NAME
    build_controller('gc', 'path/to/gains.yaml', vehicle)    # or a gains file

The GC's reference mode (ff | none | pid) comes from the gains file. Shipped names are looked up
in the installed share directory of quad_gc (ament index) and then in the source tree
(quad_gc.gains.find_gains)."""

import torch

from quad_sim.controller import Controller
from quad_sim.vehicles import VehicleParams

KINDS = ("gc", "rl")


def build_controller(kind: str, source: str, vehicle: VehicleParams, *, device="cpu",
                     dtype=torch.float32, **options) -> Controller:
    """A batched Controller of `kind` from `source` (gain-set / policy NAME or file).

    options are passed to the controller (GC: compiled, reference_point, trajectory, ...)."""
    if kind == "gc":
        from quad_gc.controller import GeometricController
        from quad_gc.gains import load_gains

        gains = load_gains(source, vehicle.name)
        return GeometricController(gains, vehicle, device=device, dtype=dtype, **options)
    if kind == "rl":
        # --- RL branch: added by the RL helper (quad_rl.policy.load_policy,
        # quad_rl.controller.PolicyController). Until then: a clear error. ---------------------
        raise NotImplementedError(
            "controller kind 'rl' is not available yet: quad_eval.controllers.build_controller "
            "needs the quad_rl branch (quad_rl.policy.load_policy + PolicyController)")
    raise ValueError(f"unknown controller kind '{kind}': use one of {KINDS}")
