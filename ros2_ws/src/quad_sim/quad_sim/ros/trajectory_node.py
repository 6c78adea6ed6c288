"""trajectory_node: the 50 Hz reference with its 10-waypoint horizon.

Follows the simulator's `episode` events and regenerates the same episode from the same pure
function (quad_sim.ball.task_episodes: quad_sim.episodes.make_episodes, or the goal sequence
of a ball-catching task), then publishes on `reference`
(trajectory_msgs/MultiDOFJointTrajectory) at every control step k, stamped t_k: point 0 = g(t_k)
with velocity (v_d, yaw rate), points 1..H = g(t_k + j dt) — exactly Trajectory.window(t_k),
what the batched rollout gives its controllers. Also publishes `reference_markers` (the whole
path, latched, and the current goal).

Clock modes, one code path (`_publish_step(k)`):
* lockstep: triggered by `/clock`; a stamp t_k on the control grid of the current episode is
  answered at once (if not already published) together with t_{k+1} (published one step
  ahead); a stamp beyond the known episode waits until its `episode` event arrives (the two
  topics are not ordered with respect to each other).
* realtime: a wall timer at the control rate publishes the step the wall clock is in.
"""

import torch
from geometry_msgs.msg import Point
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from quad_sim.ball import task_episodes
from quad_sim.lockstep import CLOCK_MODES, EpisodeInfo, parse_event
from quad_sim.names import BASE_FRAME, EE_FRAME, WORLD_FRAME
from quad_sim.ros.conversions import ns_to_stamp, reference_message, stamp_to_ns
from quad_sim.ros.params import Param, declare_parameters, one_of, positive
from quad_sim.ros.qos import EVENT_QOS, LATCHED_MARKER_QOS, MARKER_QOS, STATE_QOS
from quad_sim.ros.spin import run_node
from quad_sim.tasks import CONTROL_DT, HORIZON
from quad_sim.warp_core import warm_up

PARAMS = [
    Param("clock_mode", "lockstep", "realtime | lockstep", one_of(*CLOCK_MODES), read_only=True),
    Param(
        "horizon",
        HORIZON,
        "future waypoints per reference message",
        lambda v: None if 0 <= v <= 100 else f"must be in [0, 100], got {v}",
        read_only=True,
    ),
    Param(
        "goal_marker_period",
        0.1,
        "sim seconds between goal markers (0: none)",
        lambda v: None if v >= 0 else f"must be >= 0, got {v}",
    ),
    Param("path_samples", 500, "points of the latched path marker", positive),
]


class TrajectoryNode(Node):
    def __init__(self, node_name: str = "trajectory_node", **kwargs):
        super().__init__(node_name, **kwargs)
        declare_parameters(self, PARAMS)
        self.clock_mode = self.get_parameter("clock_mode").value
        self.horizon = self.get_parameter("horizon").value
        torch.set_num_threads(1)
        warm_up(dtypes=(torch.float64,))  # the reference is float64; loaded now
        self.pub_ref = self.create_publisher(MultiDOFJointTrajectory, "reference", STATE_QOS)
        self.pub_path = self.create_publisher(MarkerArray, "reference_markers", LATCHED_MARKER_QOS)
        self.pub_goal = self.create_publisher(MarkerArray, "goal_markers", MARKER_QOS)
        self.create_subscription(String, "episode", self._on_episode, EVENT_QOS)
        self.episode: EpisodeInfo | None = None
        self.trajectory = None
        self.pending: list[int] = []
        self.last_k = None
        self.last_goal_ns = None
        self.reference_msg = None
        if self.clock_mode == "lockstep":
            self.create_subscription(Clock, "/clock", self._on_clock, STATE_QOS)
        else:
            self.create_timer(CONTROL_DT / 4, self._on_timer)

    def _on_episode(self, msg: String):
        data = parse_event(msg.data)
        if data.get("event") != "start":
            return
        info = EpisodeInfo(data)
        if self.episode is not None and info.episode_id <= self.episode.episode_id:
            return  # a replayed (transient-local) event we already follow
        self.episode = info
        self.control_dt = float(data["control_dt"])
        batch = task_episodes(
            data["task"], data["seed"], [data["index"]], data["purpose"], dtype=torch.float64
        )
        self.trajectory = batch.trajectory
        self.episode_started(data)
        self.joint = EE_FRAME if data["track"] == "ee" else BASE_FRAME
        self.last_k = None
        self.reference_msg = None  # a new episode may have a new control_dt
        self._publish_path()
        pending, self.pending = self.pending, []
        for stamp in pending:
            self._on_stamp(stamp)

    def episode_started(self, data: dict):
        """Hook for subclasses (ball_node): a new episode `data` (the start event) begins."""

    def step_published(self, k: int, stamp: int):
        """Hook for subclasses (ball_node): the reference of control step k (stamp ns) is out."""

    def _on_clock(self, msg: Clock):
        self._on_stamp(stamp_to_ns(msg.clock))

    def _on_stamp(self, stamp: int):
        ep = self.episode
        if ep is None or stamp > ep.end_ns:
            self.pending = [s for s in self.pending[-8:] if s != stamp] + [stamp]
            return
        k = ep.control_step(stamp)
        if k is None:
            return
        if self.last_k is not None and k < self.last_k - 1:
            return  # an old stamp
        if self.last_k is None or k > self.last_k or k == self.last_k - 1:
            # new, or the simulator re-offering step k (a subscriber matched late): (re)publish
            self._publish_step(k)
        if k + 1 <= ep.steps:
            # the reference is known ahead: publish the next step's now, so that it already waits
            # at the controller when the odometry of t_{k+1} arrives (one hop less per step)
            self._publish_step(k + 1)

    def _on_timer(self):
        ep = self.episode
        if ep is None:
            return
        now = self.get_clock().now().nanoseconds
        if not ep.covers(now):
            return
        k = (now - ep.start_ns) // ep.control_dt_ns
        if k != self.last_k:
            self._publish_step(int(k))

    def _publish_step(self, k: int):
        """Publish the reference window of control step k of the current episode."""
        ep = self.episode
        self.last_k = k
        t = torch.full((1,), k * self.control_dt, dtype=torch.float64)
        window = self.trajectory.window(t, self.horizon, self.control_dt)
        stamp = ep.start_ns + k * ep.control_dt_ns
        goals = window.goals[0].tolist()
        self.reference_msg = reference_message(
            goals, window.rate[0].tolist(), stamp, self.control_dt, self.joint, self.reference_msg
        )
        self.pub_ref.publish(self.reference_msg)  # reused every step: publish serializes
        self.step_published(k, stamp)
        period = self.get_parameter("goal_marker_period").value
        if period > 0 and (
            self.last_goal_ns is None
            or stamp - self.last_goal_ns >= period * 1e9
            or stamp < self.last_goal_ns
        ):
            self.last_goal_ns = stamp
            self.pub_goal.publish(MarkerArray(markers=[self._goal_marker(stamp, goals[0])]))

    def _goal_marker(self, stamp: int, goal) -> Marker:
        m = Marker()
        m.header.stamp, m.header.frame_id = ns_to_stamp(stamp), WORLD_FRAME
        m.ns, m.id, m.type = "goal", 0, Marker.SPHERE
        m.pose.position = Point(x=goal[0], y=goal[1], z=goal[2])
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = 0.08
        m.color.r, m.color.g, m.color.a = 1.0, 0.6, 1.0
        return m

    def _publish_path(self):
        ep = self.episode
        n = self.get_parameter("path_samples").value
        duration = ep.steps * self.control_dt
        t = torch.linspace(0.0, duration, n, dtype=torch.float64)
        goals = torch.cat([self.trajectory.at(x)[:, :3] for x in t.tolist()]).tolist()
        m = Marker()
        m.header.stamp, m.header.frame_id = ns_to_stamp(ep.start_ns), WORLD_FRAME
        m.ns, m.id, m.type, m.action = "reference_path", 0, Marker.LINE_STRIP, Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x = 0.02
        m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.6, 0.0, 0.8
        m.points = [Point(x=g[0], y=g[1], z=g[2]) for g in goals]
        self.pub_path.publish(MarkerArray(markers=[m]))


def main(args=None):
    raise SystemExit(run_node(TrajectoryNode, "trajectory_node", args))


if __name__ == "__main__":
    main()
