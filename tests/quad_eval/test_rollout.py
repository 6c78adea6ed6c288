"""Batched closed-loop rollouts with the GC: history, progress, batched trials, episode sets."""

import numpy as np
import torch

from quad_eval.controllers import build_controller
from quad_eval.rollout import RolloutConfig, rollout
from quad_gc.controller import GeometricController, gain_tensors
from quad_gc.gains import GainSet
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR

MAN = dict(kp_xy=16.0, kp_z=25.0, kv_xy=8.0, kv_z=10.0, kR_xy=400.0, kR_z=9.0, kw_xy=40.0, kw_z=6.0)


def test_gc_rollout_keeps_history_and_reports_progress():
    eps = make_episodes("hover", 0, range(5), purpose="eval")
    calls = []
    ctrl = build_controller("gc", "GC-Man", AERIAL_MANIPULATOR)
    res = rollout(
        ctrl,
        eps,
        RolloutConfig(vehicle=AERIAL_MANIPULATOR, steps=40, keep_history=True),
        progress=lambda k, n: calls.append((k, n)),
    )
    assert res.metrics.error_history.shape == (5, 40, 2)
    assert calls[0] == (1, 40) and calls[-1] == (40, 40) and len(calls) == 40
    # position error shrinks from the initial hover offset
    h = res.metrics.error_history
    assert (h[:, -1, 0] < h[:, 0, 0]).all()


def test_several_trials_in_one_rollout_equal_separate_rollouts():
    """The tuner evaluates a batch of Optuna trials as one rollout: it must score each trial
    exactly as a rollout of that gain set alone."""
    sets = [GainSet(**MAN), GainSet(**{**MAN, "kp_xy": 35.0, "kR_xy": 700.0, "kv_z": 3.0})]
    eps = make_episodes("lissajous", 0, range(4), purpose="tune")
    cfg = RolloutConfig(vehicle=QUADROTOR, steps=60)
    both = eps.index(torch.arange(4).repeat(2))
    ctrl = GeometricController(gain_tensors(sets, repeat=4), QUADROTOR, mode="ff")
    joint = rollout(ctrl, both, cfg).metrics.reward.view(2, 4)
    for i, s in enumerate(sets):
        alone = rollout(GeometricController(s, QUADROTOR), eps, cfg).metrics.reward
        assert torch.allclose(joint[i], alone, atol=1e-5)


def test_evaluation_and_tuning_episodes_never_coincide():
    """By construction (the purpose is hashed into every episode): no evaluation episode equals a
    tuning (or training) episode, for any index, seed or task we use."""
    for task in ("lissajous", "hover"):
        for seed in (0, 1):
            sets = {}
            for purpose in ("eval", "tune", "train"):
                e = make_episodes(task, seed, range(2000), purpose=purpose, dtype=torch.float64)
                sets[purpose] = np.concatenate(
                    (
                        e.trajectory.offset.numpy(),
                        e.position_offset.numpy(),
                        e.yaw[:, None].numpy(),
                    ),
                    1,
                )
            for a, b in (("eval", "tune"), ("eval", "train"), ("tune", "train")):
                rows_a = {r.tobytes() for r in sets[a]}
                assert not rows_a & {r.tobytes() for r in sets[b]}, (task, seed, a, b)


def test_a_second_delta_p_scores_the_same_flights_as_a_rollout_at_that_delta_p():
    """also_delta_p: the reward at another tolerance equals that of a rollout whose objective
    uses it; the RMSEs and failures are the same flights'."""
    from quad_eval.objective import ObjectiveConfig

    eps = make_episodes("lissajous", 0, range(6), purpose="eval", dtype=torch.float64)
    ctrl = build_controller("gc", "GC-Opt-Liss-FF", QUADROTOR, dtype=torch.float64)
    both = rollout(ctrl, eps, RolloutConfig(QUADROTOR, steps=60, also_delta_p=(0.8,))).metrics
    at_08 = rollout(
        ctrl, eps, RolloutConfig(QUADROTOR, steps=60, objective=ObjectiveConfig(delta_p=0.8))
    ).metrics
    torch.testing.assert_close(both.reward_at[0.8], at_08.reward, rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(both.pos_rmse, at_08.pos_rmse, rtol=0, atol=0)
    assert (both.reward_at[0.8] > both.reward).all()  # the wide kernel forgives more
