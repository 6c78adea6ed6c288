"""PolicyController: a trained policy behind the shared Controller interface (batched; batch 1
in the policy node). Observation -> network -> clipped, scaled wrench, with the same code as
training (quad_rl.observation, quad_rl.action)."""

import torch

from quad_rl.action import ActionScaling
from quad_rl.observation import ObservationLayout, build_observation
from quad_rl.policy import NumpyMLP, Policy, load_policy
from quad_sim.control_interface import Observation
from quad_sim.vehicles import VehicleParams, vehicle_mismatch


def check_vehicle(policy: Policy, vehicle: VehicleParams) -> None:
    """Refuse a policy trained for another vehicle (quad_sim.vehicles.vehicle_mismatch)."""
    why = vehicle_mismatch(policy.metadata.get("vehicle", {}), vehicle)
    if why:
        raise ValueError(f"policy '{policy.name}' was {why}")


class PolicyController:
    """Batched RL controller. Stateless (an MLP), so reset() is a no-op."""

    def __init__(
        self,
        policy: Policy | str,
        vehicle: VehicleParams,
        *,
        device="cpu",
        dtype=torch.float32,
        mode: str | None = None,
        point: str | None = None,
        fast_batch1: bool = True,
    ):
        """policy: a loaded Policy, a NAME or a file. mode/point: optional expectations
        ('ff'|'none', 'ee'|'com'); a policy that was trained otherwise is refused.
        fast_batch1: run batch-1 calls on CPU through the numpy copy of the network (same
        weights, float32; ~5x lower latency than eager torch for the policy node)."""
        if not isinstance(policy, Policy):
            policy = load_policy(policy, device, vehicle_name=vehicle.name)
        self.policy = policy
        self.layout: ObservationLayout = self.policy.layout
        if mode is not None and mode != self.layout.mode:
            raise ValueError(
                f"policy '{self.policy.name}' observes reference mode '{self.layout.mode}', "
                f"but mode '{mode}' was requested"
            )
        if point is not None and point != self.layout.point:
            raise ValueError(
                f"policy '{self.policy.name}' observes the '{self.layout.point}', "
                f"but '{point}' was requested"
            )
        check_vehicle(self.policy, vehicle)
        self.vehicle = vehicle
        self.device, self.dtype = torch.device(device), dtype
        self.network = self.policy.network.to(device=self.device, dtype=dtype)
        self.scaling = ActionScaling.for_vehicle(vehicle)
        self.ee_offset_b = torch.tensor(vehicle.ee_offset, device=self.device, dtype=dtype)
        cpu = self.device.type == "cpu" and self.policy.network.activation == "elu"
        self._numpy = NumpyMLP(self.network) if fast_batch1 and cpu else None
        if self.network.obs_size != self.layout.size:
            raise ValueError(
                f"policy network input {self.network.obs_size} != "
                f"observation size {self.layout.size}"
            )

    @property
    def horizon(self) -> int:
        """Future goals the reference window must contain (0 in mode 'none')."""
        return self.layout.horizon if self.layout.mode == "ff" else 0

    def reset(self, mask: torch.Tensor) -> None:
        return None

    def observe(self, observation: Observation) -> torch.Tensor:
        obs = build_observation(observation, self.layout, self.ee_offset_b)
        if obs.shape[1] != self.network.obs_size:
            raise ValueError(
                f"observation of size {obs.shape[1]} does not fit the policy input "
                f"{self.network.obs_size}"
            )
        return obs

    @torch.inference_mode()
    def act_raw(self, obs: torch.Tensor) -> torch.Tensor:
        """Network output (N, 4), unclipped, for a prepared observation batch."""
        return self.network(obs)

    @torch.inference_mode()
    def act(self, observation: Observation) -> torch.Tensor:
        obs = self.observe(observation)
        if self._numpy is not None and obs.shape[0] == 1:
            out = torch.from_numpy(self._numpy(obs.numpy())).to(self.dtype)
        else:
            out = self.network(obs)
        return self.scaling.to_wrench(out)
