"""ball_node: ball catching through the ROS graph (SPEC.md experiment 4; quad_sim.ball).

The trajectory node of a ball-catching task ('ball-<T>', e.g. 'ball-1.53'): it follows the
simulator's `episode` events like trajectory_node (same clock modes, same stamps) and publishes
on `reference` the goal of the current throw (the crossing point, a constant reference), plus,
at every control step, the ball:
* `ball/odom` (nav_msgs/Odometry): position (world) of the ball in flight, identity orientation,
  twist = its velocity (child frame `ball`, axes aligned with the world);
* `markers` (visualization_msgs/MarkerArray, namespaces 'ball' and 'catch_point'): the ball and
  the crossing point of the current throw, for RViz and Foxglove.
The throws are regenerated from (task, seed, index, purpose) by the pure quad_sim.ball, so the
bag analysis (`analyze`) recomputes the same crossings and counts the catches.
"""

from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from visualization_msgs.msg import Marker, MarkerArray

from quad_sim.ball import make_throws, parse_task
from quad_sim.names import WORLD_FRAME
from quad_sim.ros.conversions import fill_odometry, ns_to_stamp
from quad_sim.ros.qos import MARKER_QOS, STATE_QOS
from quad_sim.ros.spin import run_node
from quad_sim.ros.trajectory_node import TrajectoryNode

BALL_FRAME = "ball"
BALL_DIAMETER = 0.07
"""Marker size, m (the catch radius is 0.04 m)."""


class BallNode(TrajectoryNode):
    def __init__(self, **kwargs):
        super().__init__("ball_node", **kwargs)
        self.pub_ball = self.create_publisher(Odometry, "ball/odom", STATE_QOS)
        self.pub_markers = self.create_publisher(MarkerArray, "markers", MARKER_QOS)
        self.throws = None

    def episode_started(self, data: dict):
        config = parse_task(data["task"])
        if config is None:
            self.get_logger().error(
                f"ball_node: task '{data['task']}' is not a ball-catching "
                "task (ball-<T>): no ball published"
            )
            self.throws = None
            return
        self.throws = make_throws(config, data["seed"], [data["index"]], data["purpose"])

    def step_published(self, k: int, stamp: int):
        if self.throws is None:
            return
        pos, vel, j = self.throws.ball_at(k * self.control_dt)
        msg = Odometry()
        fill_odometry(
            msg,
            stamp,
            BALL_FRAME,
            pos[0].tolist(),
            (0.0, 0.0, 0.0, 1.0),
            vel[0].tolist(),
            (0.0, 0.0, 0.0),
        )
        self.pub_ball.publish(msg)
        self.pub_markers.publish(
            MarkerArray(
                markers=[
                    _sphere(stamp, "ball", pos[0], BALL_DIAMETER, (0.9, 0.1, 0.1)),
                    _sphere(
                        stamp,
                        "catch_point",
                        self.throws.crossing_w[0, j],
                        2 * self.throws.config.catch_radius,
                        (0.1, 0.8, 0.1),
                    ),
                ]
            )
        )


def _sphere(stamp: int, ns: str, p, size: float, rgb) -> Marker:
    m = Marker()
    m.header.stamp, m.header.frame_id = ns_to_stamp(stamp), WORLD_FRAME
    m.ns, m.id, m.type, m.action = ns, 0, Marker.SPHERE, Marker.ADD
    m.pose.position = Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = size
    m.color.r, m.color.g, m.color.b, m.color.a = *rgb, 1.0
    return m


def main(args=None):
    raise SystemExit(run_node(BallNode, "ball_node", args))


if __name__ == "__main__":
    main()
