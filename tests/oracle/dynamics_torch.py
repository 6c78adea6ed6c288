"""Test oracle: the former eager-torch implementation of quad_sim.dynamics (pure torch).

Kept only under tests/, independent of the Warp kernels, so that the parity tests compare the
kernels with a separate transcription of the same model. Not a production path.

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
"""

import math

import torch

from quad_sim.dynamics import DynamicsConfig
from quad_sim.state import Plant, State
from quad_sim.vehicles import GRAVITY


def clip_wrench(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Clip a commanded wrench (N, 4) to [0, f_max] thrust and the symmetric moment limits."""
    thrust = torch.minimum(wrench[:, 0].clamp(min=0.0), plant.max_thrust)
    moments = torch.maximum(torch.minimum(wrench[:, 1:], plant.moment_limits), -plant.moment_limits)
    return torch.cat((thrust[:, None], moments), 1)


def rotor_speeds_for(plant: Plant, wrench: torch.Tensor) -> torch.Tensor:
    """Desired rotor speeds (N, 4) rad/s for a wrench (N, 4) by the inverse allocation,
    saturated to [0, Omega_max]."""
    omega_sq = (wrench @ plant.allocation_unit_inv.T) / plant.thrust_coefficient[:, None]
    return omega_sq.clamp(0.0, plant.max_rotor_speed**2).sqrt()


def wrench_from_rotors(plant: Plant, rotor_speed: torch.Tensor) -> torch.Tensor:
    """Wrench (N, 4) produced by rotor speeds (N, 4): k_t * A_unit @ Omega^2."""
    return plant.thrust_coefficient[:, None] * (rotor_speed.square() @ plant.allocation_unit.T)


def _derivative(plant: Plant, x: torch.Tensor, wrench: torch.Tensor) -> torch.Tensor:
    """Time derivative of the packed state x = [p(3), v(3), q(4), omega_b(3)] (N, 13)."""
    v, q, w = x[:, 3:6], x[:, 6:10], x[:, 10:13]
    qx, qy, qz, qw = q.unbind(1)
    body_z = torch.stack(
        (2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)), 1
    )
    acc = body_z * (wrench[:, :1] / plant.mass[:, None])
    acc = torch.cat((acc[:, :2], acc[:, 2:] - GRAVITY), 1)
    qv = q[:, :3]
    q_dot = 0.5 * torch.cat(
        (qw[:, None] * w + torch.linalg.cross(qv, w), -(qv * w).sum(1, keepdim=True)), 1
    )
    jw = plant.inertia * w
    w_dot = (wrench[:, 1:] - torch.linalg.cross(w, jw)) / plant.inertia
    return torch.cat((v, acc, q_dot, w_dot), 1)


def pack(state: State) -> torch.Tensor:
    return torch.cat((state.position_w, state.velocity_w, state.quaternion_wb, state.omega_b), 1)


def rk4(plant: Plant, x: torch.Tensor, wrenches: tuple, dt: float) -> torch.Tensor:
    """One RK4 step of the packed state with the wrench at t, t + dt/2 and t + dt."""
    w0, wm, w1 = wrenches
    k1 = _derivative(plant, x, w0)
    k2 = _derivative(plant, x + 0.5 * dt * k1, wm)
    k3 = _derivative(plant, x + 0.5 * dt * k2, wm)
    k4 = _derivative(plant, x + dt * k3, w1)
    return x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def _advance(
    plant: Plant,
    x: torch.Tensor,
    rotor: torch.Tensor,
    failed: torch.Tensor,
    command: torch.Tensor,
    model: str,
    dt: float,
    substeps: int,
):
    """Pure-tensor core of `step`."""
    bad_command = ~torch.isfinite(command).all(1)
    command = torch.where(bad_command[:, None], torch.zeros_like(command), command)
    bad = bad_command | failed
    if model == "simple":
        w = clip_wrench(plant, command)
        wrenches = (w, w, w)
    else:
        target = rotor_speeds_for(plant, clip_wrench(plant, command))
        tau = plant.motor_time_constant  # 0: the limit of no lag
        lags = [math.exp(-s / tau) if tau > 0 else float(s == 0) for s in (0.0, dt / 2, dt)]
    for _ in range(substeps):
        if model != "simple":
            speeds = [target + (rotor - target) * a for a in lags]
            wrenches = tuple(wrench_from_rotors(plant, s) for s in speeds)
            rotor_new = speeds[2]
        else:
            rotor_new = rotor
        x_new = rk4(plant, x, wrenches, dt)
        q = x_new[:, 6:10]
        x_new = torch.cat((x_new[:, :6], q / q.norm(dim=1, keepdim=True), x_new[:, 10:]), 1)
        bad = bad | ~torch.isfinite(x_new).all(1) | ~torch.isfinite(rotor_new).all(1)
        keep = bad[:, None]
        x, rotor = torch.where(keep, x, x_new), torch.where(keep, rotor, rotor_new)
    return x, rotor, bad


def step(
    plant: Plant, state: State, command: torch.Tensor, config: DynamicsConfig, substeps: int = 1
) -> State:
    """Advance N vehicles by `substeps` physics steps under the commanded wrench (N, 4),
    held constant (zero-order hold).

    A vehicle whose command or resulting state is non-finite is flagged in `failed` and its
    state is left as it was before the offending step (never propagated)."""
    x, rotor, failed = _advance(
        plant,
        pack(state),
        state.rotor_speed,
        state.failed,
        command,
        config.model,
        config.dt,
        substeps,
    )
    return State(x[:, 0:3], x[:, 3:6], x[:, 6:10], x[:, 10:13], rotor, failed)
