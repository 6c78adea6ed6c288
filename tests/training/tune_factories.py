"""Factories (quad_sim.controller_factory) for the generic tuner's tests: the GC with its gains
as keywords, and one that returns no Controller; and ScoresTogether, a problem wrapper that
makes the two-worker tests deterministic."""

import os
import time
from pathlib import Path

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


class ScoresTogether:
    """A tuning problem (training.tuning) whose processes each wait, before scoring their first
    batch, until N of them have come that far (a file per process in FOLDER; at most 120 s).
    Each worker has asked its first trials by then, so every worker of a shared study completes
    some, however the processes' start-up times fall: without it, a worker that starts first
    can take every trial of a small study before the other has imported torch."""

    def __init__(self, problem, folder: Path, n: int):
        self.problem, self.folder, self.n = problem, Path(folder), n
        self.arrived = False

    def __getattr__(self, name):  # cfg, space, metrics, params: the wrapped problem's
        if name == "problem":  # not set yet (unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.problem, name)

    def rewards(self, param_sets, condition):
        if not self.arrived:
            self.arrived = True
            (self.folder / str(os.getpid())).touch()
            deadline = time.monotonic() + 120
            while len(list(self.folder.iterdir())) < self.n and time.monotonic() < deadline:
                time.sleep(0.02)
        return self.problem.rewards(param_sets, condition)
