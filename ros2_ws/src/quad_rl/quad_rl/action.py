"""Action clipping and scaling (pure torch, batched): policy output a in [-1, 1]^4 -> wrench.

thrust = (a0 + 1) / 2 * T/W * m g     (0 .. maximum collective thrust, N)
M_x, M_y = a1, a2 * 0.5 N m           (roll / pitch moment limits)
M_z     = a3 * 0.025 N m              (yaw moment limit)

Always with the NOMINAL vehicle (mass, T/W, limits): under domain randomisation the policy,
like GC, keeps its nominal model and the plant clips what it cannot produce.
"""

from dataclasses import dataclass

import torch

from quad_sim.vehicles import VehicleParams

NUM_ACTIONS = 4


@dataclass(frozen=True)
class ActionScaling:
    """Affine map of a clipped action to a wrench: wrench = offset + scale * clip(a, -1, 1)."""

    max_thrust: float
    """Maximum collective thrust T/W * m g of the nominal vehicle (N)."""
    moment_limits: tuple[float, float, float]
    """Roll, pitch, yaw moment limits (N m)."""

    @staticmethod
    def for_vehicle(vehicle: VehicleParams) -> "ActionScaling":
        return ActionScaling(
            float(vehicle.max_thrust), tuple(float(m) for m in vehicle.moment_limits)
        )

    @property
    def scale(self) -> tuple[float, float, float, float]:
        return (self.max_thrust / 2, *self.moment_limits)

    @property
    def offset(self) -> tuple[float, float, float, float]:
        return (self.max_thrust / 2, 0.0, 0.0, 0.0)

    def to_dict(self) -> dict:
        return {
            "max_thrust": self.max_thrust,
            "moment_limits": list(self.moment_limits),
            "formula": "wrench = offset + scale * clip(a, -1, 1)",
            "scale": list(self.scale),
            "offset": list(self.offset),
        }

    def to_wrench(self, action: torch.Tensor) -> torch.Tensor:
        """(N, 4) actions -> (N, 4) wrench [f_T N, M_x, M_y, M_z N m]; non-finite stays non-finite
        (the simulator then flags the vehicle as failed rather than flying a silent zero)."""
        a = action.clamp(-1.0, 1.0)
        scale = torch.tensor(self.scale, dtype=a.dtype, device=a.device)
        offset = torch.tensor(self.offset, dtype=a.dtype, device=a.device)
        return offset + scale * a

    def to_action(self, wrench: torch.Tensor) -> torch.Tensor:
        """Inverse map (unclipped): the action that commands `wrench`."""
        scale = torch.tensor(self.scale, dtype=wrench.dtype, device=wrench.device)
        offset = torch.tensor(self.offset, dtype=wrench.dtype, device=wrench.device)
        return (wrench - offset) / scale
