"""Per-episode metrics (quad_eval.metrics) against hand-computed numbers."""

import math

import pytest
import torch

from quad_eval.metrics import EpisodeAccumulator, EpisodeMetrics, summarize
from quad_eval.objective import FAILURE_STEP_REWARD, ObjectiveConfig, StepErrors

F64 = torch.float64


def step_errors(position_x, yaw):
    """Errors of N episodes: position error along x (m) and yaw error (rad), the rest zero."""
    n = len(position_x)
    position = torch.zeros(n, 3, dtype=F64)
    position[:, 0] = torch.tensor(position_x, dtype=F64)
    return StepErrors(position, torch.tensor(yaw, dtype=F64), torch.zeros(n, 3, dtype=F64),
                      torch.zeros(n, 3, dtype=F64))


# Three episodes, four control steps:
#  0: constant 0.3 m position error             -> 15 e^-0.9 every step
#  1: perfect position, yaw errors 0.1, -0.2, 0.3, 0 -> 15 - 4 |yaw|
#  2: 0.1 m, 0.2 m, then 11 m (diverged at step 2), then back to 0.5 m (still failed)
POSITION = [[0.3, 0.0, 0.1], [0.3, 0.0, 0.2], [0.3, 0.0, 11.0], [0.3, 0.0, 0.5]]
YAW = [[0.0, 0.1, 0.0], [0.0, -0.2, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.0]]


def accumulate(keep_history=False, failed_state=None):
    acc = EpisodeAccumulator(3, ObjectiveConfig(), keep_history=keep_history)
    rewards = []
    for k in range(4):
        flag = None if failed_state is None else failed_state[k]
        rewards.append(acc.add(step_errors(POSITION[k], YAW[k]), flag))
    return acc.result(), torch.stack(rewards, 1)


def test_average_reward_rmse_and_failure_by_hand():
    metrics, rewards = accumulate()
    r0 = 15 * math.exp(-0.9)
    assert rewards[0].tolist() == pytest.approx([r0] * 4)
    assert rewards[1].tolist() == pytest.approx([14.6, 14.2, 13.8, 15.0])
    assert rewards[2].tolist() == pytest.approx(
        [15 * math.exp(-0.1), 15 * math.exp(-0.4), FAILURE_STEP_REWARD, FAILURE_STEP_REWARD])
    expected_reward = [r0, 14.4, (15 * math.exp(-0.1) + 15 * math.exp(-0.4) - 200) / 4]
    assert metrics.reward.tolist() == pytest.approx(expected_reward)  # ep 2: -44.0932
    assert metrics.pos_rmse.tolist() == pytest.approx([0.3, 0.0, math.sqrt((0.01 + 0.04) / 2)])
    assert metrics.yaw_rmse.tolist() == pytest.approx([0.0, math.sqrt(0.14 / 4), 0.0])
    assert metrics.failed.tolist() == [False, False, True]
    assert metrics.error_history is None


def test_simulator_failure_flag_fails_the_episode_from_that_step():
    flags = [torch.tensor(f) for f in ([False, False, False], [True, False, False],
                                       [False, False, False], [False, False, False])]
    metrics, rewards = accumulate(failed_state=flags)
    r0 = 15 * math.exp(-0.9)
    assert rewards[0].tolist() == pytest.approx([r0] + [FAILURE_STEP_REWARD] * 3)
    assert metrics.reward[0].item() == pytest.approx((r0 - 300) / 4)
    assert metrics.pos_rmse[0].item() == pytest.approx(0.3)  # over the one flown step
    assert metrics.failed.tolist() == [True, False, True]


def test_history_holds_errors_until_failure():
    metrics, _ = accumulate(keep_history=True)
    history = metrics.error_history
    assert history.shape == (3, 4, 2)
    assert history[0, :, 0].tolist() == pytest.approx([0.3] * 4)
    assert history[1, :, 1].tolist() == pytest.approx([0.1, 0.2, 0.3, 0.0])
    assert history[2, :2, 0].tolist() == pytest.approx([0.1, 0.2])
    assert torch.isnan(history[2, 2:]).all()


def test_a_crashed_episode_scores_below_a_bad_flight():
    acc = EpisodeAccumulator(2, ObjectiveConfig())
    for k in range(500):
        nan = float("nan") if k >= 250 else 0.0  # episode 0 crashes half-way
        acc.add(step_errors([nan, 9.0], [0.0, math.pi - 1e-9]))
    metrics = acc.result()
    assert metrics.failed.tolist() == [True, False]
    assert metrics.reward[0] < metrics.reward[1]
    assert metrics.reward.tolist() == pytest.approx([(15 * 250 - 100 * 250) / 500, -4 * math.pi])


def test_summary_statistics_by_hand():
    metrics = EpisodeMetrics(
        reward=torch.tensor([1.0, 2.0, 3.0, 4.0]),
        pos_rmse=torch.tensor([0.1, 0.1, 0.3, 0.5]),
        yaw_rmse=torch.tensor([0.0, 0.0, 0.0, 0.4]),
        failed=torch.tensor([False, False, True, False]),
    )
    s = summarize(metrics)
    assert s["episodes"] == 4 and s["failures"] == 1
    assert s["reward_mean"] == pytest.approx(2.5)
    assert s["reward_std"] == pytest.approx(math.sqrt(1.25))  # population std
    assert s["reward_median"] == pytest.approx(2.5)
    assert s["reward_iqr"] == pytest.approx([1.75, 3.25])  # linear interpolation
    assert s["pos_rmse_mean"] == pytest.approx(0.25)
    assert s["pos_rmse_median"] == pytest.approx(0.2)
    assert s["yaw_rmse_iqr"] == pytest.approx([0.0, 0.1])
