"""Shipped Opt gain sets beat the hand-tuned GC-Man on held-out evaluation episodes."""

import pytest
import torch

from quad_eval.rollout import RolloutConfig, rollout
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import list_gains, load_gains
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import load_vehicle

EPISODES = 12
"""Held-out episodes per check ('eval' purpose, seed 0: never a tuning episode)."""


def _cases():
    cases = [("quadrotor", "GC-Opt-Liss-FF")]
    for name in list_gains("aerial_manipulator"):
        if name.startswith("GC-Opt-") and name.endswith("-FF"):
            cases.append(("aerial_manipulator", name))
    return cases


@pytest.mark.parametrize(("vehicle_name", "name"), _cases())
def test_tuned_set_beats_gc_man_on_held_out_episodes_of_its_task(vehicle_name, name):
    vehicle = load_vehicle(vehicle_name)
    opt = load_gains(name, vehicle_name)
    man = load_gains("GC-Man", vehicle_name)
    md = opt.metadata
    assert md["episode_purpose"] == "tune" and md["vehicle"] == vehicle_name
    eps = make_episodes(md["task"], 0, range(EPISODES), purpose="eval")
    both = eps.index(torch.arange(EPISODES).repeat(2))
    ctrl = GeometricController(gain_tensors([opt, man], repeat=EPISODES), vehicle, mode="ff")
    cfg = RolloutConfig(vehicle=vehicle, dynamics=DynamicsConfig(model=md["dynamics"]),
                        dr_level=md["dr"])
    reward = rollout(ctrl, both, cfg).metrics.reward.view(2, EPISODES).mean(1)
    assert reward[0] > reward[1], (name, reward.tolist())
