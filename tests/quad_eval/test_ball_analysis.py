"""Catches counted from a (synthetic) bag record: the end-effector from the COM odometry, the
throws regenerated from the episode, the recorded ball checked against its closed form."""

import numpy as np
from nav_msgs.msg import Odometry

from quad_eval.bag_metrics import EpisodeRecord
from quad_eval.ball_analysis import catch_summary, episode_catches
from quad_sim.ball import BallConfig, make_throws
from quad_sim.ros.conversions import fill_odometry
from quad_sim.vehicles import load_vehicle, vehicle_to_dict

START_NS, DT = 1_000_000_000, 0.02


def _record(steps=500, index=2):
    """A vehicle hovering with its end-effector at the start (0, 0, 0.5) m, heading 0."""
    v = load_vehicle("aerial_manipulator")
    com = np.array([0.0, 0.0, 0.5]) - np.array(v.ee_offset)
    odom = {
        k: (tuple(com), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for k in range(steps + 1)
    }
    start = {
        "episode_id": 1,
        "task": "ball-1.53",
        "seed": 0,
        "index": index,
        "purpose": "eval",
        "control_dt": DT,
        "steps": steps,
        "track": "ee",
        "start_ns": START_NS,
        "vehicle_params": vehicle_to_dict(v),
        "label": "frozen",
    }
    return EpisodeRecord(start, {"status": "completed"}, odom)


def _balls(throws, steps=500, error=0.0):
    msgs = []
    for k in range(steps + 1):
        p, vel, _ = throws.ball_at(k * DT)
        msgs.append(
            fill_odometry(
                Odometry(),
                START_NS + round(k * DT * 1e9),
                "ball",
                (p[0] + [error, 0, 0]).tolist(),
                (0.0, 0.0, 0.0, 1.0),
                vel[0].tolist(),
                (0.0, 0.0, 0.0),
            )
        )
    return msgs


def test_a_hovering_vehicle_misses_by_the_crossing_distance():
    th = make_throws(BallConfig(time_to_catch=1.53), 0, [2])
    c, warnings = episode_catches(_record(), _balls(th))
    assert warnings == []
    np.testing.assert_allclose(
        c["distances"], np.linalg.norm(th.crossing_w[0, :, :2], axis=1), atol=1e-12
    )
    assert c["observed"].all()
    np.testing.assert_array_equal(c["caught"], c["distances"] <= 0.04)
    rows = catch_summary({("frozen", "ball-1.53"): [c]})
    assert rows[0]["throws"] == 5 and rows[0]["catches"] == int(c["caught"].sum())


def test_short_episode_counts_only_the_crossings_it_saw_and_a_wrong_ball_is_flagged():
    th = make_throws(BallConfig(time_to_catch=1.53), 0, [2])
    c, warnings = episode_catches(_record(steps=200), _balls(th, 200, error=1e-3))
    # 4 s: the crossings at 1.53 s and 3.53 s are inside, the others are not counted
    np.testing.assert_array_equal(c["observed"], [True, True, False, False, False])
    assert not c["caught"][2:].any()
    assert len(warnings) == 1 and "off its closed-form flight" in warnings[0]
    _, warnings = episode_catches(_record(), [])
    assert "no ball odometry" in warnings[0]
