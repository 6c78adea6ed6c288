"""The objective of SPEC.md (quad_eval.objective) against hand-computed values.

r/dt = 15 exp(-|e_p|^2 / delta_p) - 4 |wrap(e_psi)| - 0.05 |e_v| - 0.01 |e_omega|."""

import math

import pytest
import torch

from quad_eval.objective import (
    DIVERGENCE_DISTANCE,
    FAILURE_STEP_REWARD,
    MAX_REWARD,
    ObjectiveConfig,
    StepErrors,
    diverged,
    reward_rate,
    tracking_errors,
)
from quad_sim.rotation import rot_z
from quad_sim.state import PointState
from quad_sim.tasks import ReferenceWindow

F64 = torch.float64


def point(position, velocity=(0.0, 0.0, 0.0), yaw=0.0, omega_w=(0.0, 0.0, 0.0)):
    yaw_t = torch.tensor([yaw], dtype=F64)
    return PointState(
        torch.tensor([position], dtype=F64),
        torch.tensor([velocity], dtype=F64),
        yaw_t,
        torch.tensor([omega_w], dtype=F64),
        rot_z(yaw_t),
    )


def reference(position, yaw=0.0, velocity=(0.0, 0.0, 0.0), yaw_rate=0.0, horizon=10):
    goal = torch.tensor([[*position, yaw]], dtype=F64)
    return ReferenceWindow(
        goal[:, None].expand(1, horizon + 1, 4).clone(),
        torch.tensor([[*velocity, yaw_rate]], dtype=F64),
    )


def errors(position=(0.0, 0.0, 0.0), yaw=0.0, velocity=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0)):
    return StepErrors(
        torch.tensor([position], dtype=F64),
        torch.tensor([yaw], dtype=F64),
        torch.tensor([velocity], dtype=F64),
        torch.tensor([omega], dtype=F64),
    )


def r(e, **config):
    return float(reward_rate(e, ObjectiveConfig(**config))[0])


def test_perfect_tracking_scores_the_maximum_15():
    """The point exactly on a moving, turning reference: p, yaw, v and omega = (0, 0, yaw')."""
    p = point((1.0, -2.0, 3.0), velocity=(0.5, 0.2, -1.0), yaw=2.0, omega_w=(0.0, 0.0, 0.7))
    ref = reference((1.0, -2.0, 3.0), yaw=2.0, velocity=(0.5, 0.2, -1.0), yaw_rate=0.7)
    e = tracking_errors(p, ref)
    assert MAX_REWARD == 15.0
    for kernel in ("squared", "linear"):
        assert r(e, kernel=kernel) == pytest.approx(15.0, abs=1e-12)


def test_tracking_errors_are_point_minus_reference():
    p = point((1.0, 2.0, 3.0), velocity=(1.0, 0.0, 0.0), yaw=3.0, omega_w=(0.1, 0.2, 0.3))
    ref = reference((0.5, 2.5, 3.0), yaw=-3.0, velocity=(0.0, 1.0, 0.0), yaw_rate=0.5)
    e = tracking_errors(p, ref)
    assert e.position[0].tolist() == pytest.approx([0.5, -0.5, 0.0])
    assert float(e.yaw[0]) == pytest.approx(6.0 - 2 * math.pi)  # wrapped: -0.283 rad, not 6
    assert e.velocity[0].tolist() == pytest.approx([1.0, -1.0, 0.0])
    assert e.omega[0].tolist() == pytest.approx([0.1, 0.2, -0.2])  # omega_d = (0, 0, yaw')


@pytest.mark.parametrize(
    "kw,kernel,delta_p,expected",
    [
        # |e_p| = 0.3: squared 15 e^-0.9, linear 15 e^-3
        (dict(position=(0.1, 0.2, 0.2)), "squared", 0.1, 6.098544896),
        (dict(position=(0.1, 0.2, 0.2)), "linear", 0.1, 0.746806026),
        (
            dict(position=(0.0, 0.0, 0.3)),
            "squared",
            0.8,
            13.403961,
        ),  # annealed tolerance: 15 e^-0.1125
        (dict(position=(0.0, 0.0, 0.3)), "linear", 0.8, 10.309339),  # 15 e^-0.375
        # yaw 0.5 rad: 15 - 2; velocity |(3, 4, 0)| = 5: - 0.25; omega |(1, 2, 2)| = 3: - 0.03
        (dict(yaw=0.5), "squared", 0.1, 13.0),
        (dict(yaw=-0.5), "linear", 0.1, 13.0),
        (dict(velocity=(3.0, 4.0, 0.0), omega=(1.0, 2.0, 2.0)), "squared", 0.1, 14.72),
        # all together: 15 e^-0.9 - 2 - 0.05 - 0.02
        (
            dict(
                position=(0.0, 0.3, 0.0), yaw=0.5, velocity=(0.0, 0.0, 1.0), omega=(0.0, 2.0, 0.0)
            ),
            "squared",
            0.1,
            4.028544896,
        ),
        # far away: the kernel vanishes, only the penalties remain
        (
            dict(position=(5.0, 0.0, 0.0), yaw=math.pi, velocity=(10.0, 0, 0)),
            "squared",
            0.1,
            -4 * math.pi - 0.5,
        ),
    ],
)
def test_hand_computed_rewards(kw, kernel, delta_p, expected):
    assert r(errors(**kw), kernel=kernel, delta_p=delta_p) == pytest.approx(expected, abs=1e-6)


def test_reward_is_batched_and_keeps_its_dtype():
    e = StepErrors(
        torch.tensor([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]),
        torch.tensor([0.0, 0.5]),
        torch.zeros(2, 3),
        torch.zeros(2, 3),
    )
    out = reward_rate(e, ObjectiveConfig())
    assert out.shape == (2,) and out.dtype == torch.float32
    assert out.tolist() == pytest.approx([15.0, 15 * math.exp(-0.9) - 2.0], abs=1e-5)


def test_divergence():
    assert DIVERGENCE_DISTANCE == 10.0
    cases = [
        (errors(position=(9.9, 0.0, 0.0)), False),
        (errors(position=(6.0, 6.0, 6.0)), True),  # |e| = 10.39 m
        (errors(position=(10.5, 0.0, 0.0)), True),
        (errors(velocity=(float("nan"), 0.0, 0.0)), True),
        (errors(yaw=float("inf")), True),
        (errors(omega=(0.0, float("-inf"), 0.0)), True),
        (errors(position=(0.0, float("nan"), 0.0)), True),
        (errors(velocity=(100.0, 0.0, 0.0)), False),  # fast but within 10 m: still flying
    ]
    for e, expected in cases:
        assert bool(diverged(e)[0]) is expected


def test_crashing_never_beats_flying_badly():
    """The failure score is below anything a flight within 10 m scores unless it moves
    absurdly fast (here 20 m/s and 20 rad/s off, pi off in yaw, at the divergence distance)."""
    bad = errors(
        position=(9.99, 0.0, 0.0), yaw=-math.pi, velocity=(20.0, 0.0, 0.0), omega=(20.0, 0.0, 0.0)
    )
    assert not diverged(bad)[0]
    assert r(bad) > FAILURE_STEP_REWARD / 5


def test_config_validation():
    with pytest.raises(ValueError, match="kernel"):
        ObjectiveConfig(kernel="huber")
    for delta in (0.0, -0.1, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="delta_p"):
            ObjectiveConfig(delta_p=delta)
    assert ObjectiveConfig() == ObjectiveConfig(delta_p=0.1, kernel="squared")
