"""The policies shipped in quad_rl/config/policies load by NAME, carry complete metadata and fly
through the shared controller factory."""

from pathlib import Path

import pytest
import torch

from quad_eval.controllers import build_controller
from quad_rl.policy import list_policies, load_policy, resolve_policy_path
from quad_sim.control_interface import observe
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import load_vehicle

SHIPPED = Path(__file__).resolve().parents[2] / "ros2_ws/src/quad_rl/config/policies"
EXPECTED = [
    "quadrotor/RL-Opt-Liss-FF",
    "aerial_manipulator/RL-Opt-Liss-FF",
    "aerial_manipulator/RL-Opt-Hover-None-EE",
    "aerial_manipulator/RL-Opt-Hover-None-COM",
]


@pytest.mark.parametrize("entry", EXPECTED)
def test_shipped_policy(entry):
    vehicle_name, name = entry.split("/")
    if not (SHIPPED / f"{entry}.pt").is_file():
        pytest.fail(f"shipped policy {entry}.pt is missing")
    assert entry in list_policies()
    assert resolve_policy_path(name, vehicle_name) == resolve_policy_path(f"{name}_{vehicle_name}")
    policy = load_policy(name, vehicle_name=vehicle_name)
    meta = policy.metadata
    assert meta["vehicle"]["name"] == vehicle_name
    assert meta["command"].startswith(
        ("python training/train_rl.py --config RL-Opt-", "python -m training.campaign")
    )
    assert meta["eval"]["episodes"] == 1000 and meta["eval"]["purpose"] == "eval"
    assert meta["commit"] and meta["training"]["env_steps"] > 0
    mode = "none" if "-None" in name else "ff"
    point = "com" if name.endswith("-COM") else ("ee" if vehicle_name != "quadrotor" else None)
    assert policy.layout.mode == mode and (point is None or policy.layout.point == point)
    vehicle = load_vehicle(vehicle_name)
    controller = build_controller("rl", name, vehicle)
    task = "hover" if "Hover" in name else "lissajous"
    eps = make_episodes(task, 0, range(3), purpose="eval")
    plant = eps.plant(vehicle)
    t = torch.zeros(3)
    wrench = controller.act(
        observe(eps.initial_state(plant), plant.ee_offset_b, eps.trajectory.window(t, 10), t)
    )
    assert wrench.shape == (3, 4) and torch.isfinite(wrench).all()
