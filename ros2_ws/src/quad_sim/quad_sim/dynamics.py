"""Batched 6-DoF rigid-body dynamics of a quadrotor: one fused Warp kernel (CPU or CUDA).

World frame ENU (gravity -9.81 z), body frame FLU. Input: collective thrust f_T (N) along
body z and body moments M (N m), as a wrench (N, 4) = [f_T, Mx, My, Mz].

Both models first box-clip the commanded wrench to the platform limits ([0, f_max] thrust,
symmetric moment limits; `clip_wrench`).

* Simple: the clipped wrench acts directly.
* Realistic: clipped wrench -> desired rotor speeds by the inverse allocation, clipped to
  [0, Omega_max] (rotor saturation); first-order motor lag Omega' = (Omega_d - Omega) / tau_m,
  solved exactly over the step; the wrench that acts comes from the actual rotor speeds.

Integrator: classical RK4 over one physics step (dt = 0.01 s) on (p, v, q, omega), the wrench
evaluated at the RK stage times, then the quaternion is renormalised (keeps R on SO(3)). RK4 is
chosen because the position error over 3 s of agile flight must stay below 5 mm of a fine
reference integration (explicit Euler at 100 Hz is ~170 mm off); see tests/quad_sim.

One thread integrates one vehicle over all substeps (the Warp maths in quad_sim.dynamics_kernels,
launched through quad_sim.warp_core: generic in float32 /
float64, zero-copy on the torch tensors). tests/oracle/dynamics_torch.py is an independent
eager-torch transcription the tests compare this kernel with.
"""

import math
from dataclasses import dataclass

import torch

from quad_sim.state import Plant, State
from quad_sim.warp_core import Kernel, as_dtype

MODELS = ("simple", "realistic")


@dataclass(frozen=True)
class DynamicsConfig:
    """How to integrate the dynamics."""

    model: str = "simple"
    """'simple' or 'realistic'."""
    dt: float = 0.01
    """Physics step, s (100 Hz)."""

    def __post_init__(self):
        if self.model not in MODELS:
            raise ValueError(f"dynamics model must be one of {MODELS}, got '{self.model}'")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dynamics dt must be positive, got {self.dt}")


def _kernels():
    """The kernel module (imported on the first launch: Warp loads then, not at import)."""
    from quad_sim import dynamics_kernels

    return dynamics_kernels


_STEP = Kernel(lambda: _kernels().step_kernel)
_CLIP = Kernel(lambda: _kernels().clip_kernel)
_TARGETS = Kernel(lambda: _kernels().rotor_targets_kernel)
_WRENCH = Kernel(lambda: _kernels().rotor_wrench_kernel)


def _like(plant: Plant, t: torch.Tensor) -> torch.Tensor:
    return t.to(dtype=plant.mass.dtype)


def clip_wrench(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Clip a commanded wrench (N, 4) to [0, f_max] thrust and the symmetric moment limits."""
    wrench = _like(plant, wrench)
    out = torch.empty_like(wrench)
    _CLIP.launch(
        wrench.shape[0],
        wrench.dtype,
        wrench.device,
        command=wrench,
        max_thrust=plant.max_thrust,
        moment_limits=plant.moment_limits,
        out=out,
    )
    return out


def rotor_speeds_for(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Desired rotor speeds (N, 4) rad/s for a wrench (N, 4) by the inverse allocation,
    saturated to [0, Omega_max]."""
    wrench = _like(plant, wrench)
    out = torch.empty_like(wrench)
    _TARGETS.launch(
        wrench.shape[0],
        wrench.dtype,
        wrench.device,
        wrench=wrench,
        k_t=plant.thrust_coefficient,
        alloc_inv=plant.allocation_unit_inv,
        max_speed_sq=plant.max_rotor_speed**2,
        out=out,
    )
    return out


def wrench_from_rotors(plant: Plant, rotor_speed: torch.Tensor) -> torch.Tensor:
    """Wrench (N, 4) produced by rotor speeds (N, 4): k_t * A_unit @ Omega^2."""
    rotor_speed = _like(plant, rotor_speed)
    out = torch.empty_like(rotor_speed)
    _WRENCH.launch(
        rotor_speed.shape[0],
        rotor_speed.dtype,
        rotor_speed.device,
        speed=rotor_speed,
        k_t=plant.thrust_coefficient,
        alloc=plant.allocation_unit,
        out=out,
    )
    return out


def plant_args(plant: Plant, dt: float) -> dict:
    """The plant arguments of the kernels that integrate the dynamics (by name), for physics
    step dt (s): the motor lag over half and a whole step, exp(-dt / 2 tau), exp(-dt / tau)."""
    tau = plant.motor_time_constant
    lag_half, lag_full = (math.exp(-dt / 2 / tau), math.exp(-dt / tau)) if tau > 0 else (0.0, 0.0)
    return dict(
        mass=plant.mass,
        inertia=plant.inertia,
        max_thrust=plant.max_thrust,
        k_t=plant.thrust_coefficient,
        moment_limits=plant.moment_limits,
        alloc=plant.allocation_unit,
        alloc_inv=plant.allocation_unit_inv,
        max_speed_sq=plant.max_rotor_speed**2,
        lag_half=lag_half,
        lag_full=lag_full,
        dt=dt,
    )


_FIELDS = (3, 3, 4, 3, 4)
"""Columns of the step kernel's output: position, velocity, quaternion, omega_b, rotor speeds."""


def step(
    plant: Plant, state: State, command: torch.Tensor, config: DynamicsConfig, substeps: int = 1
) -> State:
    """Advance N vehicles by `substeps` physics steps under the commanded wrench (N, 4),
    held constant (zero-order hold).

    A vehicle whose command or resulting state is non-finite is flagged in `failed` and its
    state is left as it was before the offending step (never propagated)."""
    x = state.position_w
    n, dtype = x.shape[0], x.dtype
    out = torch.empty(n, 17, dtype=dtype, device=x.device)
    failed = torch.empty(n, dtype=torch.bool, device=x.device)
    _STEP.launch(
        n,
        dtype,
        x.device,
        **plant_args(plant, config.dt),
        **state.kernel_args(rotor=True),
        command=as_dtype(command, dtype),
        realistic=int(config.model == "realistic"),
        substeps=int(substeps),
        out=out,
        failed_out=failed,
    )
    return State(*out.split(_FIELDS, 1), failed)
