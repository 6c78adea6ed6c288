"""Flight animations from bags (issue 24.3): `analyze --animate` on every task's bag, the file
decodes with the expected frame count and size, the first frame draws the bag's first
odometry, several bags / controllers side by side, the GIF fallback, one-line errors, and the
benchmark summary's animation. Bags are written offline with BagWriter, laid out like a
recorder's (odometry, reference with its horizon, ball odometry, episode events), and one ball
catching bag is recorded through the nodes (the Lissajous one: tests/examples/
test_example_node.py)."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from quad_eval import animation as anim
from quad_eval.analyze_cli import main as analyze_main
from quad_eval.bag import BagWriter, read_bag
from quad_sim.ball import make_throws, parse_task, task_episodes
from quad_sim.lockstep import episode_event
from quad_sim.ros.conversions import (
    fill_odometry,
    odometry_arrays,
    quat_rotate,
    reference_message,
)
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR, vehicle_to_dict
from tests.quad_eval.episode_events import DT_NS, completed_end

NS = "/quad"
STEPS = 50
DT = 0.02
SMALL = "320x180"
FRAMES = 26
"""Frames of a STEPS-step episode at 25 fps: control steps 0, 2, ..., 50."""
TASKS = [("lissajous", QUADROTOR), ("hover", AERIAL_MANIPULATOR), ("ball-1.53", AERIAL_MANIPULATOR)]


def _quaternion(yaw, roll):
    """(x, y, z, w) of R = Rz(yaw) Rx(roll)."""
    sy, cy, sr, cr = math.sin(yaw / 2), math.cos(yaw / 2), math.sin(roll / 2), math.cos(roll / 2)
    return (cy * sr, sy * sr, sy * cr, cy * cr)


def write_task_bag(
    path, task="lissajous", vehicle=QUADROTOR, labels=("pd",), episodes=2, reference=True
):
    """A recorder-like bag of `episodes` episodes per label: the vehicle flies near the
    reference (tracked point = g(t) + a few cm, yawing and rolling), with the reference topic
    (unless `reference` is False) and, for ball catching, the ball odometry."""
    track = vehicle.default_point
    offset = vehicle.ee_offset if track == "ee" else (0.0, 0.0, 0.0)
    w = BagWriter(path, "mcap", {"run": "synthetic"})
    w.write_string(f"{NS}/run_metadata", 1, json.dumps({"task": task, "vehicle": vehicle.name}))
    for topic, msgtype in (
        ("episode", "std_msgs/msg/String"),
        ("odom", "nav_msgs/msg/Odometry"),
        ("reference", "trajectory_msgs/msg/MultiDOFJointTrajectory"),
        ("ball/odom", "nav_msgs/msg/Odometry"),
    ):
        w.add_topic(f"{NS}/{topic}", msgtype)
    log, eid = 10, 0

    def put(topic, msg):
        nonlocal log
        log += 1
        w.write_raw(f"{NS}/{topic}", log, serialize_message(msg))

    for label in labels:
        for e in range(episodes):
            start_ns = 1_000_000_000 + eid * (STEPS + 5) * DT_NS
            traj = task_episodes(task, 0, [e], dtype=torch.float64).trajectory
            config = parse_task(task)
            throws = make_throws(config, 0, [e]) if config else None
            start = dict(
                event="start",
                episode_id=eid,
                task=task,
                seed=0,
                index=e,
                purpose="eval",
                vehicle=vehicle.name,
                vehicle_params=vehicle_to_dict(vehicle),
                dynamics="simple",
                dr_level=0.0,
                track=track,
                steps=STEPS,
                start_ns=start_ns,
                control_dt=DT,
                physics_dt=0.01,
                clock_mode="lockstep",
                dtype="float64",
                label=label,
                run_id="r",
            )
            put("episode", String(data=episode_event(**start)))
            for k in range(STEPS + 1):
                stamp, t = start_ns + k * DT_NS, k * DT
                window = traj.window(torch.tensor([t], dtype=torch.float64), 10, DT)
                goal = window.goals[0, 0].tolist()
                q = _quaternion(goal[3] + 0.3 * math.sin(3 * t), 0.2 * math.sin(2 * t))
                r = quat_rotate(q, offset)
                p = [goal[i] - r[i] + 0.03 * math.sin(t + i) for i in range(3)]
                put(
                    "odom",
                    fill_odometry(Odometry(), stamp, "base_link", p, q, (0.0,) * 3, (0.0,) * 3),
                )
                if reference:
                    put(
                        "reference",
                        reference_message(
                            window.goals[0].tolist(), window.rate[0].tolist(), stamp, DT
                        ),
                    )
                if throws is not None:
                    ball, _, _ = throws.ball_at(t)
                    put(
                        "ball/odom",
                        fill_odometry(
                            Odometry(),
                            stamp,
                            "ball",
                            ball[0].tolist(),
                            (0.0, 0.0, 0.0, 1.0),
                            (0.0,) * 3,
                            (0.0,) * 3,
                        ),
                    )
            end = completed_end(eid, e, start_ns, STEPS, label)
            put("episode", String(data=episode_event(**end)))
            eid += 1
    w.close()
    return path


def first_odometry(bag, label=None, index=0):
    """(position, quaternion) of the first odometry of episode `index` of `label`."""
    b = read_bag(bag, topics=[f"{NS}/odom", f"{NS}/episode"])
    starts = [json.loads(m.data) for _, m in b.get(f"{NS}/episode")]
    s = next(
        d
        for d in starts
        if d["event"] == "start" and d["index"] == index and (label is None or d["label"] == label)
    )
    for _, m in b.get(f"{NS}/odom"):
        if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == s["start_ns"]:
            p, q, _, _ = odometry_arrays(m)
            return np.array(p), np.array(q)
    raise AssertionError("no first odometry")


def decode_mp4(path):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    frames = list(reader)
    return meta, frames


# ----------------------------------------------------------------------------- pure parts
def test_vehicle_geometry_in_the_world_frame():
    level = anim.vehicle_geometry((1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0), 0.12, (0.0, 0.16, 0.0))
    assert np.allclose(level.rotors, [[1.12, 2, 3], [1, 2.12, 3], [0.88, 2, 3], [1, 1.88, 3]])
    assert np.allclose(level.ee, [1.0, 2.16, 3.0])
    assert np.allclose(level.axes, np.eye(3) * anim.AXIS_LENGTH + [1.0, 2.0, 3.0])
    # yawed by +90 deg: body x -> world y, body y (the arm) -> world -x
    yawed = anim.vehicle_geometry(
        (0.0, 0.0, 0.0), _quaternion(math.pi / 2, 0.0), 0.12, (0.0, 0.16, 0.0)
    )
    assert np.allclose(yawed.rotors[0], [0.0, 0.12, 0.0])
    assert np.allclose(yawed.ee, [-0.16, 0.0, 0.0])
    assert np.allclose(
        np.linalg.norm(yawed.discs - yawed.rotors[:, None], axis=-1), anim.ROTOR_RADIUS
    )
    assert anim.vehicle_geometry((0, 0, 0), (0, 0, 0, 1.0), 0.12).ee is None


def test_frames_play_in_real_time():
    assert anim.frame_steps(500, 0.02, 25) == (list(range(0, 501, 2)), 25.0)
    assert anim.frame_steps(STEPS, DT, 25)[0] == list(range(0, STEPS + 1, 2))
    ks, fps = anim.frame_steps(51, 0.02, 12.5)
    assert ks[-1] == 51 and ks[:3] == [0, 4, 8] and fps == 12.5


# ----------------------------------------------------------------------------- every task
@pytest.mark.parametrize("task,vehicle", TASKS, ids=[t for t, _ in TASKS])
def test_analyze_animates_every_task(tmp_path, task, vehicle):
    bag = write_task_bag(tmp_path / "run" / "bag", task, vehicle)
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--animate", "--out", str(out), "--size", SMALL]) == 0
    video = out / "figures" / f"flight_{task}_episode0.mp4"
    assert video.is_file()
    assert f"](figures/{video.name})" in (out / "summary.md").read_text()
    meta, frames = decode_mp4(video)
    assert meta["size"] == (320, 180) and len(frames) == FRAMES
    assert len(frames[0]) == 320 * 180 * 3
    # the data the first frame draws: the bag's first odometry (and the tracked point on it)
    flights = anim.load_flights(bag)
    fig = anim.FlightFigure(flights, size=(320, 180))
    try:
        fig.draw(0)
        p, q = first_odometry(bag)
        panel = fig.panels[0]
        assert np.allclose(np.ravel(panel["com"].get_data_3d()), p, atol=1e-12)
        assert np.allclose(fig.drawn[0][1][0], p, atol=1e-12)
        if vehicle.is_manipulator:
            ee = np.ravel(panel["ee"].get_data_3d())
            assert np.allclose(ee, p + np.array(quat_rotate(tuple(q), vehicle.ee_offset)))
        flight = flights[0]
        assert flight.reference_source == "recorded"
        assert flight.horizon_w.shape == (STEPS + 1, 10, 3)
        assert np.isnan(flight.pos_error[0]) and np.all(flight.pos_error[1:] < 0.1)
        if task.startswith("ball"):
            ball = np.ravel(panel["ball"].get_data_3d())
            assert np.allclose(ball, [0.0, 0.0, 2.0])  # launched 2 m above the start
            assert np.allclose(
                flight.goal_w[0], make_throws(parse_task(task), 0, [0]).crossing_w[0, 0]
            )  # the catch point of throw 0
    finally:
        fig.close()


# ----------------------------------------------------------------------------- side by side
def test_two_bags_side_by_side_and_controllers_of_one_bag(tmp_path):
    gc = write_task_bag(tmp_path / "GC" / "bag", labels=("GC",))
    both = write_task_bag(tmp_path / "both" / "bag", labels=("GC", "RL"))
    out = tmp_path / "out"
    assert (
        analyze_main(
            [
                str(gc),
                str(both),
                "--animate",
                "--episode",
                "1",
                "--controllers",
                "RL,GC",
                "--out",
                str(out),
                "--size",
                SMALL,
            ]
        )
        == 0
    )
    meta, frames = decode_mp4(out / "figures" / "flight_lissajous_episode1.mp4")
    assert meta["size"] == (320, 180) and len(frames) == FRAMES
    flights = anim.load_flights(both, controllers=["RL"], episode=1, bag_label="both")
    assert [f.label for f in flights] == ["both: RL"] and flights[0].index == 1
    p, _ = first_odometry(both, "RL", 1)
    assert np.allclose(flights[0].position_w[0], p)
    fig = anim.FlightFigure(anim.load_flights(both, episode=1), size=(320, 180))
    try:
        assert len(fig.panels) == 2
    finally:
        fig.close()


def test_gif_when_asked_or_without_ffmpeg(tmp_path, monkeypatch):
    from PIL import Image

    bag = write_task_bag(tmp_path / "run" / "bag", episodes=1)
    monkeypatch.setattr(anim, "ffmpeg_exe", lambda: None)
    assert anim.output_format("auto") == "gif"
    with pytest.raises(ValueError, match="imageio-ffmpeg"):
        anim.output_format("mp4")
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--animate", "--out", str(out), "--size", SMALL]) == 0
    gif = out / "figures" / "flight_lissajous_episode0.gif"
    with Image.open(gif) as im:
        assert im.size == (320, 180) and im.n_frames == FRAMES
    assert "![flight animation" in (out / "summary.md").read_text()


def test_reference_regenerated_when_the_bag_has_none(tmp_path):
    bag = write_task_bag(tmp_path / "bag", episodes=1, reference=False)
    flight = anim.load_flights(bag)[0]
    assert flight.reference_source == "regenerated"
    traj = task_episodes("lissajous", 0, [0], dtype=torch.float64).trajectory
    assert np.allclose(flight.goal_w[10], traj.at(10 * DT)[0, :3].numpy())
    assert np.all(flight.pos_error[1:] < 0.1)


# ----------------------------------------------------------------------------- errors
def test_bad_choices_are_one_line_errors(tmp_path, capsys):
    bag = str(write_task_bag(tmp_path / "run" / "bag", labels=("GC", "RL")))
    assert analyze_main([bag, "--animate", "--episode", "7"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "no episode 7 of GC" in err and "GC: 0..1; RL: 0..1" in err
    assert analyze_main([bag, "--animate", "--controllers", "MPC"]) == 2
    err = capsys.readouterr().err
    assert "no controller MPC" in err and "GC, RL" in err
    assert analyze_main([bag, "--episode", "0"]) == 2
    assert "add --animate" in capsys.readouterr().err
    assert analyze_main([bag, "--animate", "--size", "big"]) == 2
    assert "WIDTHxHEIGHT" in capsys.readouterr().err
    assert not (tmp_path / "run" / "analysis").exists()


# ----------------------------------------------------------------------------- benchmark
@pytest.mark.parametrize("no_report", [False, True])
def test_benchmark_summary_links_the_first_episode(tmp_path, monkeypatch, no_report):
    from quad_eval.benchmark import report

    monkeypatch.setattr(report, "ANIMATION_SIZE", (320, 180))
    run = tmp_path / "bench"
    bag = write_task_bag(run / "bag", labels=("GC", "RL"))
    args = SimpleNamespace(namespace=NS, no_report=no_report, max_dropped=0.01)
    assert report.report(args, run, bag, 1.0, 4 * STEPS, None) == 0
    video = run / "figures" / "flight_lissajous_episode0.mp4"
    if no_report:
        assert not video.exists() and not (run / "summary.md").exists()
        return
    summary = (run / "summary.md").read_text()
    assert "[flight animation: lissajous, episode 0, GC, RL (MP4)](figures/" in summary
    meta, frames = decode_mp4(video)
    ks, _ = anim.frame_steps(STEPS, DT, report.ANIMATION_FPS)
    assert meta["size"] == (320, 180) and len(frames) == len(ks)


def test_a_frame_after_the_ball_crossed_draws_without_it(tmp_path, monkeypatch):
    """Past its crossing time the ball is not drawn (NaN): the frame must still draw (the
    benchmark of a ball task crashed there, 'list' object has no attribute 'shape')."""
    import sys

    monkeypatch.setattr(sys.modules[__name__], "STEPS", 100)  # 2 s: throw 0 crosses at 1.53
    bag = write_task_bag(tmp_path / "run" / "bag", "ball-1.53", AERIAL_MANIPULATOR)
    flights = anim.load_flights(bag)
    fig = anim.FlightFigure(flights, size=(320, 180))
    try:
        fig.draw(40)  # frame 40 = control step 80, t = 1.6 s
        assert np.isnan(np.ravel(fig.panels[0]["ball"].get_data_3d())).all()
        fig.draw(5)
        assert np.isfinite(np.ravel(fig.panels[0]["ball"].get_data_3d())).all()
    finally:
        fig.close()


def test_the_view_holds_the_start_but_not_a_divergence(tmp_path):
    """A hover episode starts up to 2 m from its goal: the vehicle at t = 0 must be inside the
    drawn volume (it was drawn outside the box); a flight that diverges tens of metres away
    does not shrink the view of the others."""
    bag = write_task_bag(tmp_path / "bag", "hover", AERIAL_MANIPULATOR, episodes=1)
    flight = anim.load_flights(bag)[0]
    flight.position_w[0] = flight.goal_w[0] + [2.5, -1.5, 0.8]
    flight.position_w[-5:] = flight.goal_w[0] + [60.0, 0.0, 0.0]
    lims = anim.scene_limits([flight])
    for axis, (lo, hi) in enumerate(lims):
        assert lo < flight.position_w[0, axis] < hi
        assert lo < flight.goal_w[0, axis] < hi
    assert lims[0][1] < flight.goal_w[0, 0] + 4.0


def test_three_flights_side_by_side_in_one_row(tmp_path):
    bag = write_task_bag(tmp_path / "bag", labels=("A", "B", "C"), episodes=1)
    fig = anim.FlightFigure(anim.load_flights(bag), size=(320, 180))
    try:
        boxes = [p["ax"].get_position() for p in fig.panels]
        assert len({round(b.y0, 6) for b in boxes}) == 1  # one row, no empty cell
        assert boxes[0].x1 <= boxes[1].x0 and boxes[1].x1 <= boxes[2].x0
    finally:
        fig.close()


# ----------------------------------------------------------------------------- a real bag
@pytest.mark.ros
def test_a_ball_catching_bag_recorded_through_the_nodes(tmp_path):
    """A short lockstep run of the ball task on the aerial manipulator (real sim, ball and
    controller nodes, the recorder's bag), animated: the file decodes with the expected frame
    count and size; the first frame draws the bag's first odometry, the end-effector on its arm
    and the ball at its first recorded position."""
    from ros_helpers import new_domain, run_cli

    steps, size = 60, (320, 180)
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--task",
            "ball-1.53",
            "--vehicle",
            "aerial_manipulator",
            "--controllers",
            "gc:GC-Opt-Hover-None",
            "--episodes",
            "1",
            "--steps",
            str(steps),
            "--runs-dir",
            str(tmp_path),
            "--name",
            "b",
            "--single-process",
            "--no-report",
        ],
        new_domain(),
    )
    assert res.returncode == 0, res.stdout + res.stderr
    bag = tmp_path / "b" / "bag"
    out = tmp_path / "anim"
    assert (
        analyze_main([str(bag), "--animate", "--out", str(out), "--size", f"{size[0]}x{size[1]}"])
        == 0
    )
    meta, frames = decode_mp4(out / "figures" / "flight_ball-1.53_episode0.mp4")
    assert meta["size"] == size and len(frames) == steps // 2 + 1
    flights = anim.load_flights(bag)
    fig = anim.FlightFigure(flights, size=size)
    try:
        fig.draw(0)
        p, q = first_odometry(bag)
        panel = fig.panels[0]
        assert np.allclose(np.ravel(panel["com"].get_data_3d()), p, atol=1e-12)
        ee = p + np.array(quat_rotate(tuple(q), AERIAL_MANIPULATOR.ee_offset))
        assert np.allclose(np.ravel(panel["ee"].get_data_3d()), ee, atol=1e-12)
        balls = read_bag(bag, topics=[f"{NS}/ball/odom"]).get(f"{NS}/ball/odom")
        b0 = balls[0][1].pose.pose.position
        assert np.allclose(np.ravel(panel["ball"].get_data_3d()), [b0.x, b0.y, b0.z])
        assert flights[0].reference_source == "recorded"
    finally:
        fig.close()
