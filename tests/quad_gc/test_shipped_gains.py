"""Shipped Opt gain sets beat the hand-tuned GC-Man on held-out evaluation episodes."""

import dataclasses

import pytest

from quad_eval.evaluation import Condition, evaluate
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import list_gains, load_gains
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
    cond = Condition(vehicle, md["task"], md["dynamics"], md["dr"], "eval", 0, EPISODES)
    ctrl = GeometricController(gain_tensors([opt, man], repeat=EPISODES), vehicle, mode="ff")
    reward = evaluate(ctrl, cond, repeats=2).metrics.reward.view(2, EPISODES).mean(1)
    assert reward[0] > reward[1], (name, reward.tolist())


def test_a_gc_not_tuned_on_simple_dynamics_loses_little_under_realistic_dynamics():
    """With the SPEC rotor model (box clip first, l = 0.12 m, k_m/k_t = 0.0162 m) the hand-tuned
    GC-Man flies 32 Lissajous episodes under Realistic dynamics within 0.3 of its Simple reward
    and never diverges. With the former constants (k_m/k_t = 2.1 mm derived from the yaw limit,
    l = 0.085 m, tau_m = 0.03 s) every yaw command saturated the rotors: 8 or more of the same 32
    episodes diverge. (The Simple-tuned GC-Opt-Liss-FF is another matter: its attitude gains have
    no phase margin left for a 17 ms motor lag: docs/results/, experiment dynamics.)"""
    vehicle = load_vehicle("quadrotor")
    former = dataclasses.replace(
        vehicle,
        arm_length=0.5 / 5.886,
        drag_ratio=0.025 / (2 * 5.886),
        motor_time_constant=0.03,
        max_rotor_speed=1000.0,
    )
    gains = load_gains("GC-Man", "quadrotor")
    metrics = {}
    for label, plant_vehicle, model in (
        ("simple", vehicle, "simple"),
        ("realistic", vehicle, "realistic"),
        ("former", former, "realistic"),
    ):
        cond = Condition(plant_vehicle, "lissajous", model, purpose="eval", episodes=32)
        metrics[label] = evaluate(GeometricController(gains, vehicle), cond).metrics
    assert not metrics["simple"].failed.any() and not metrics["realistic"].failed.any()
    simple, realistic = (float(metrics[k].reward.mean()) for k in ("simple", "realistic"))
    assert realistic > simple - 0.3, (simple, realistic)
    assert int(metrics["former"].failed.sum()) >= 8
