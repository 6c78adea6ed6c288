"""quad_eval.evaluation: one Condition and one evaluate() for every caller."""

import dataclasses

import pytest
import torch

from quad_eval.controllers import build_controller
from quad_eval.evaluation import Condition, evaluate
from quad_eval.objective import ObjectiveConfig
from quad_eval.rollout import RolloutConfig, rollout
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import load_gains
from quad_sim.ball import task_episodes
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR

STEPS = 60


def _fields(m):
    return (m.reward, m.pos_rmse, m.yaw_rmse, m.failed)


@pytest.mark.parametrize(
    "vehicle,dtype", [(QUADROTOR, torch.float32), (AERIAL_MANIPULATOR, torch.float64)]
)
def test_evaluate_equals_the_hand_built_rollout_to_the_bit(vehicle, dtype):
    """evaluate() is the rollout callers used to assemble by hand (episodes, plant, DR,
    dynamics, objective), bit for bit."""
    cond = Condition(
        vehicle.name,
        "lissajous",
        dynamics="realistic",
        dr_level=0.2,
        purpose="val",
        seed=3,
        episodes=6,
        steps=STEPS,
        objective=ObjectiveConfig(delta_p=0.2),
        also_delta_p=(0.8,),
        dtype=str(dtype).removeprefix("torch."),
    )
    new = evaluate(build_controller("gc", "GC-Man", vehicle, dtype=dtype), cond, keep_history=True)
    eps = make_episodes("lissajous", 3, range(6), purpose="val", dtype=dtype)
    cfg = RolloutConfig(
        vehicle=vehicle,
        dynamics=DynamicsConfig(model="realistic"),
        dr_level=0.2,
        objective=ObjectiveConfig(delta_p=0.2),
        steps=STEPS,
        keep_history=True,
        also_delta_p=(0.8,),
    )
    with torch.inference_mode():
        old = rollout(build_controller("gc", "GC-Man", vehicle, dtype=dtype), eps, cfg)
    for a, b in zip(_fields(new.metrics), _fields(old.metrics), strict=True):
        assert torch.equal(a, b)
    assert torch.equal(new.metrics.error_history, old.metrics.error_history)
    assert torch.equal(new.metrics.reward_at[0.8], old.metrics.reward_at[0.8])
    assert torch.equal(new.final_state.position_w, old.final_state.position_w)
    assert new.metrics.error_history.shape == (6, STEPS, 2)
    assert torch.equal(new.episodes.indices, torch.arange(6))


def test_summary_records_the_condition():
    cond = Condition("quadrotor", "hover", episodes=3, steps=20, seed=1)
    result = evaluate(build_controller("gc", "GC-Man", QUADROTOR), cond)
    s = result.summary()
    assert s["episodes"] == 3 and s["steps"] == 20 and s["seed"] == 1
    assert (s["task"], s["purpose"], s["point"], s["dr_level"]) == ("hover", "eval", "com", 0.0)
    assert s["delta_p"] == 0.1 and s["failures"] == 0
    assert s["reward_mean"] == pytest.approx(
        float(result.metrics.reward.double().mean()), rel=1e-12
    )


def test_the_tracked_point_defaults_to_the_end_effector_of_a_manipulator_only():
    assert QUADROTOR.default_point == "com" and AERIAL_MANIPULATOR.default_point == "ee"
    assert Condition("aerial_manipulator").tracked_point == "ee"
    assert Condition("aerial_manipulator", point="com").tracked_point == "com"
    assert Condition("quadrotor").tracked_point == "com"
    # tracking the COM of the manipulator starts and scores the COM, not the end-effector
    ctrl = build_controller("gc", "GC-Man", AERIAL_MANIPULATOR)
    ee = evaluate(
        ctrl, Condition("aerial_manipulator", "hover", episodes=2, steps=1), keep_history=True
    )
    com = evaluate(
        build_controller("gc", "GC-Man", AERIAL_MANIPULATOR),
        Condition("aerial_manipulator", "hover", episodes=2, steps=1, point="com"),
        keep_history=True,
    )
    start = make_episodes("hover", 0, range(2)).position_offset.norm(dim=1).double()
    # both start with the tracked point at the same offset from g(0): step-1 errors are close
    # to it, and the two starts differ by the arm (0.16 m), so the COM positions differ
    assert torch.allclose(ee.metrics.error_history[:, 0, 0], start, atol=0.05)
    assert torch.allclose(com.metrics.error_history[:, 0, 0], start, atol=0.05)
    gap = (ee.final_state.position_w - com.final_state.position_w).norm(dim=1)
    assert torch.allclose(gap, torch.full((2,), 0.16), atol=0.02)


def test_repeats_batch_several_gain_sets_like_separate_evaluations():
    man = load_gains("GC-Man", "quadrotor")
    other = man.with_values(kp_xy=30.0, kR_xy=700.0)
    cond = Condition("quadrotor", purpose="tune", episodes=3, steps=STEPS)
    ctrl = GeometricController(gain_tensors([man, other], repeat=3), QUADROTOR, mode="ff")
    joint = evaluate(ctrl, cond, repeats=2).metrics.reward.view(2, 3)
    for i, g in enumerate((man, other)):
        alone = evaluate(GeometricController(g, QUADROTOR), cond).metrics.reward
        assert torch.equal(joint[i], alone)


def test_ball_batches_every_time_to_catch_in_task_order():
    cond = Condition(
        "aerial_manipulator", "ball", episodes=2, times_to_catch=(0.79, 1.53), steps=30
    )
    eps = cond.make_episodes()
    assert eps.task == "ball" and eps.num == 4
    alone = task_episodes("ball-1.53", 0, range(2))
    assert torch.equal(eps.position_offset[2:], alone.position_offset)
    ctrl = build_controller("gc", "GC-Man", AERIAL_MANIPULATOR)
    both = evaluate(ctrl, cond).metrics.reward[2:]
    one = evaluate(
        build_controller("gc", "GC-Man", AERIAL_MANIPULATOR),
        dataclasses.replace(cond, task="ball-1.53"),
    ).metrics.reward
    assert torch.equal(both, one)
    assert Condition("aerial_manipulator", "ball").control_steps == 500


@pytest.mark.parametrize(
    "changes,message",
    [
        (dict(purpose="train"), "Condition.purpose must be one of"),
        (dict(dr_level=1.0), "Condition.dr_level must be in [0, 1)"),
        (dict(point="tip"), "Condition.point must be one of"),
        (dict(episodes=0), "Condition.episodes must be an integer >= 1"),
        (dict(seed=-1), "Condition.seed must be an integer >= 0"),
        (dict(steps=2.5), "Condition.steps must be an integer >= 1"),
        (dict(task="circle"), "Condition.task must be one of"),
        (dict(dynamics="rigid"), "Condition.dynamics must be one of"),
        (dict(dtype="float16"), "Condition.dtype must be one of"),
        (dict(also_delta_p=(0.0,)), "Condition.also_delta_p must hold positive"),
        (dict(objective=0.1), "Condition.objective must be an ObjectiveConfig"),
    ],
)
def test_a_bad_condition_is_one_clear_error(changes, message):
    with pytest.raises(ValueError) as exc:
        Condition(**changes)
    assert str(exc.value).startswith(message) and "\n" not in str(exc.value)


def test_a_controller_of_another_dtype_is_refused():
    ctrl = build_controller("gc", "GC-Man", QUADROTOR, dtype=torch.float64)
    with pytest.raises(
        ValueError, match="controller computes in torch.float64 but Condition.dtype is 'float32'"
    ):
        evaluate(ctrl, Condition(episodes=1, steps=1))
    with pytest.raises(TypeError, match="condition must be a quad_eval.evaluation.Condition"):
        evaluate(ctrl, {"vehicle": "quadrotor"})
    with pytest.raises(ValueError, match="unknown vehicle 'plane'"):
        Condition("plane").vehicle_params
