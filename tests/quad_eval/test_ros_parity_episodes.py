"""Issue 26: the ROS parity compares the bag and the offline rollout episode by episode index,
and a bag lacking an episode fails the parity saying so (no broadcasting of one value against
two). No ROS node is started here."""

import pytest
import torch

from quad_eval.experiments.ros_parity import bag_values, compare
from quad_eval.metrics import EpisodeMetrics


def _row(index, reward, label="GC", failed=False):
    return {
        "label": label,
        "index": index,
        "episode_id": index,
        "status": "completed",
        "reward": reward,
        "pos_rmse": 0.1 * (index + 1),
        "yaw_rmse": 0.01 * (index + 1),
        "failed": failed,
    }


def _offline(rewards):
    n = len(rewards)
    return EpisodeMetrics(
        reward=torch.tensor(rewards, dtype=torch.float64),
        pos_rmse=0.1 * torch.arange(1, n + 1, dtype=torch.float64),
        yaw_rmse=0.01 * torch.arange(1, n + 1, dtype=torch.float64),
        failed=torch.zeros(n, dtype=torch.bool),
    )


def test_a_bag_lacking_the_last_episode_fails_with_a_count_message():
    rows = [_row(0, 13.5)]  # the bag lost episode 1
    with pytest.raises(ValueError, match=r"holds 1 scored episodes .* has 2 .*missing \[1\]"):
        bag_values(rows, "GC", 2)


def test_episodes_are_matched_by_index_not_by_position():
    # rows out of order, another controller's and an unscored row in between
    with pytest.raises(ValueError, match=r"missing \[0\]; unexpected \[2\]"):
        bag_values([_row(1, 12.0), _row(2, 11.0)], "GC", 2)
    rows = [
        _row(1, 12.0),
        _row(0, 13.0, label="RL"),
        {**_row(2, ""), "status": "aborted"},
        _row(0, 13.0),
    ]
    ros = bag_values(rows, "GC", 2)
    assert ros["reward"].tolist() == [13.0, 12.0]
    rel, same = compare(ros, _offline([13.0, 12.0]))
    assert same and max(rel.values()) == 0.0
    rel, _ = compare(ros, _offline([13.0, 12.0 * (1 + 1e-3)]))
    assert rel["reward"] == pytest.approx(1e-3 / (1 + 1e-3), rel=1e-6)


def test_an_episode_recorded_twice_is_a_mismatch():
    with pytest.raises(ValueError, match="holds 3 scored episodes"):
        bag_values([_row(0, 1.0), _row(1, 2.0), _row(1, 2.0)], "GC", 2)
