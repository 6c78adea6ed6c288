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
    return StepErrors(
        position,
        torch.tensor(yaw, dtype=F64),
        torch.zeros(n, 3, dtype=F64),
        torch.zeros(n, 3, dtype=F64),
    )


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
        [15 * math.exp(-0.1), 15 * math.exp(-0.4), FAILURE_STEP_REWARD, FAILURE_STEP_REWARD]
    )
    expected_reward = [r0, 14.4, (15 * math.exp(-0.1) + 15 * math.exp(-0.4) - 200) / 4]
    assert metrics.reward.tolist() == pytest.approx(expected_reward)  # ep 2: -44.0932
    assert metrics.pos_rmse.tolist() == pytest.approx([0.3, 0.0, math.sqrt((0.01 + 0.04) / 2)])
    assert metrics.yaw_rmse.tolist() == pytest.approx([0.0, math.sqrt(0.14 / 4), 0.0])
    assert metrics.failed.tolist() == [False, False, True]
    assert metrics.error_history is None


def test_simulator_failure_flag_fails_the_episode_from_that_step():
    flags = [
        torch.tensor(f)
        for f in (
            [False, False, False],
            [True, False, False],
            [False, False, False],
            [False, False, False],
        )
    ]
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
    # the RMSEs over the three episodes that did not fail (the failed one's 0.3 is undefined)
    assert s["pos_rmse_mean"] == pytest.approx(0.7 / 3)
    assert s["pos_rmse_median"] == pytest.approx(0.1)
    assert s["yaw_rmse_iqr"] == pytest.approx([0.0, 0.2])


def test_an_episode_failing_at_step_0_has_no_rmse_in_any_table(tmp_path):
    """Its RMSEs are undefined (no step flown), not 0: NaN / '-' / an empty cell, out of every
    RMSE mean, counted in the failures; the reward mean is unchanged (-100 every step)."""
    from collections import namedtuple
    from types import SimpleNamespace

    from quad_eval.bag_metrics import analyze_bag
    from quad_eval.bag_report import format_table, write_report
    from quad_eval.experiments.tables import change_markdown, change_rows
    from quad_eval.metrics import reported_rmse
    from quad_eval.metrics_csv import offline_rows
    from tests.quad_eval.test_bag_integrity import write_run_bag

    acc = EpisodeAccumulator(2, ObjectiveConfig())
    for _ in range(4):
        acc.add(step_errors([0.2, 0.3], [0.1, 0.0]), torch.tensor([True, False]))
    m = acc.result()
    assert m.failed.tolist() == [True, False]
    assert math.isnan(reported_rmse(m, "pos_rmse")[0]) and reported_rmse(m, "pos_rmse")[1] == 0.3
    s = summarize(m)
    assert s["failures"] == 1 and s["pos_rmse_mean"] == pytest.approx(0.3)  # not 0.15
    assert s["yaw_rmse_mean"] == 0.0 and s["pos_rmse_iqr"] == pytest.approx([0.3, 0.3])
    assert s["reward_mean"] == pytest.approx((FAILURE_STEP_REWARD + 15 * math.exp(-0.9)) / 2)
    rows = offline_rows(
        m,
        run="r",
        label="gc",
        vehicle="quadrotor",
        task="hover",
        seed=0,
        indices=[0, 1],
        purpose="eval",
        dynamics="simple",
        dr_level=0.0,
    )
    assert (rows[0]["pos_rmse"], rows[0]["yaw_rmse"]) == ("", "")
    assert rows[1]["pos_rmse"] == 0.3 and rows[0]["reward"] == FAILURE_STEP_REWARD

    only_failed = EpisodeMetrics(*(x[:1] for x in (m.reward, m.pos_rmse, m.yaw_rmse, m.failed)))
    table = format_table([{"label": "gc", **summarize(only_failed)}])
    assert (
        "| gc | 1 | 1 | -100.000 ± 0.000 | -100.000 [-100.000, -100.000] | - | - | - | - |" in table
        and "nan" not in table
    )

    # the experiments' change table (trained vs evaluation conditions)
    Cond = namedtuple("Cond", "name")
    ev, tr = Cond("eval"), Cond("train")
    model = SimpleNamespace(label="GC", key="gc")
    exp = SimpleNamespace(cells=[(model, ev), (model, tr)], models=[model])
    result = SimpleNamespace(
        experiment=exp, has=lambda _: True, metrics={("gc", ev): m, ("gc", tr): only_failed}
    )
    (row,) = change_rows(result)
    assert row["pos_rmse_evaluation"] == pytest.approx(0.3)
    assert math.isnan(row["pos_rmse_training"]) and math.isnan(row["pos_rmse_change"])
    assert row["reward_training"] == FAILURE_STEP_REWARD
    assert "- → 0.300 (-)" in change_markdown([row])

    # a bag: the failed episode's row has no RMSE, the table's RMSE is the other episode's
    bag = tmp_path / "b"
    write_run_bag(bag, failed_at=(0, 0))
    res = analyze_bag(bag)
    assert [r["status"] for r in res.rows] == ["failed", "completed"]
    assert res.rows[0]["pos_rmse"] == res.rows[0]["yaw_rmse"] == "" and res.rows[0]["failed"]
    assert res.rows[0]["reward"] == FAILURE_STEP_REWARD
    table = write_report([res], tmp_path / "out")
    pos = res.rows[1]["pos_rmse"]
    assert f"| pd | 2 | 1 | {(-100 + res.rows[1]['reward']) / 2:.3f} ± " in table
    assert f"| {pos:.4f} ± 0.0000 | {pos:.4f} [{pos:.4f}, {pos:.4f}] |" in table
    csv_row = (tmp_path / "out" / "metrics.csv").read_text().splitlines()[1].split(",")
    assert csv_row[11:15] == ["-100.0", "", "", "True"]


def test_the_agreeing_prefix_ends_at_the_first_step_that_differs():
    from quad_eval.metrics import agreeing_prefix, histories_agree

    b = torch.tensor([[[0.1, 0.2], [0.1, 0.0], [0.3, 0.4], [0.5, 0.5]]] * 2, dtype=torch.float64)
    a = b.clone()
    a[0, 2, 0] *= 1 + 1e-5  # episode 0 leaves at step 2 (relative 1e-5 > 1e-6) ...
    a[0, 3] = b[0, 3]  # ... and agreeing again later does not extend the prefix
    a[1, 1, 1] = 5e-11  # an error near 0: within the absolute floor
    a[1, 3] = b[1, 3] = float("nan")  # both failed: NaN agrees with NaN
    assert histories_agree(a, b, 1e-6).tolist() == [[True, True, False, True]] + [[True] * 4]
    assert agreeing_prefix(a, b, 1e-6).tolist() == [2, 4]
    a[1, 3, 0] = 0.5  # a NaN against a number does not agree
    assert agreeing_prefix(a, b, 1e-6).tolist() == [2, 3]
