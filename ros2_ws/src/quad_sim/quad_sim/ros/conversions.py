"""Conversions between the pure batched types (State, ReferenceWindow, wrench tensors) and the
standard ROS messages of the interface (no rclpy import: message classes only).

Conventions (DESIGN.md, REP-105): nav_msgs/Odometry carries the pose in `header.frame_id`
(world, ENU) and the twist in `child_frame_id` (base_link for the COM, ee_link for the
end-effector; the arm is rigid, so ee_link has the body attitude). Quaternions (x, y, z, w).
Everything here works on batch 1 with plain float64 Python arithmetic (cheap at batch 1).
"""

import math

import torch
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Transform, Twist, WrenchStamped
from nav_msgs.msg import Odometry
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from quad_sim.names import BASE_FRAME, EE_FRAME, WORLD_FRAME
from quad_sim.state import State
from quad_sim.tasks import ReferenceWindow

# ----------------------------------------------------------------------------- small math


def stamp_to_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def set_stamp(stamp: Time, ns: int) -> None:
    """Write integer ns into an existing builtin_interfaces/Time (no new message)."""
    stamp.sec, stamp.nanosec = divmod(int(ns), 1_000_000_000)


def quat_rotate(q, v):
    """R(q) v for a unit quaternion q = (x, y, z, w) and a 3-vector v (tuples of floats)."""
    x, y, z, w = q
    vx, vy, vz = v
    # t = 2 q_v x v ; v' = v + w t + q_v x t
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def quat_rotate_inverse(q, v):
    """R(q)^T v."""
    x, y, z, w = q
    return quat_rotate((-x, -y, -z, w), v)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def yaw_quaternion(yaw: float):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def quaternion_yaw(q) -> float:
    """Heading of the body x axis (same as quad_sim.rotation.yaw_of)."""
    x, y, z, w = q
    return math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))


def unwrap_near(angle: float, reference: float) -> float:
    """angle + 2 pi n closest to reference."""
    return angle + 2 * math.pi * round((reference - angle) / (2 * math.pi))


# ----------------------------------------------------------------------------- odometry


def fill_odometry(
    msg: Odometry, stamp_ns: int, child_frame: str, position_w, quaternion_wb, velocity_w, omega_b
) -> Odometry:
    """Fill an Odometry: pose in world, twist in the child (body-fixed) frame (REP-105)."""
    set_stamp(msg.header.stamp, stamp_ns)
    if msg.header.frame_id != WORLD_FRAME:
        msg.header.frame_id = WORLD_FRAME
    if msg.child_frame_id != child_frame:
        msg.child_frame_id = child_frame
    pose = msg.pose.pose
    pose.position.x, pose.position.y, pose.position.z = position_w
    o = pose.orientation
    o.x, o.y, o.z, o.w = quaternion_wb
    v_b = quat_rotate_inverse(quaternion_wb, velocity_w)
    tw = msg.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = v_b
    tw.angular.x, tw.angular.y, tw.angular.z = omega_b
    return msg


def odometry_pair(
    state: State, ee_offset_b, stamp_ns: int, out: tuple[Odometry, Odometry] | None = None
) -> tuple[Odometry, Odometry]:
    """COM odometry (base_link) and end-effector odometry (ee_link) of vehicle 0 of `state`;
    out: two messages to fill in place (a publisher reuses them every step: rclpy serializes
    a message when it is published)."""
    p = tuple(state.position_w[0].tolist())
    q = tuple(state.quaternion_wb[0].tolist())
    v = tuple(state.velocity_w[0].tolist())
    w = tuple(state.omega_b[0].tolist())
    r = tuple(float(x) for x in ee_offset_b)
    com, ee = out if out is not None else (Odometry(), Odometry())
    fill_odometry(com, stamp_ns, BASE_FRAME, p, q, v, w)
    rp = quat_rotate(q, r)
    rv = quat_rotate(q, cross(w, r))
    fill_odometry(
        ee,
        stamp_ns,
        EE_FRAME,
        (p[0] + rp[0], p[1] + rp[1], p[2] + rp[2]),
        q,
        (v[0] + rv[0], v[1] + rv[1], v[2] + rv[2]),
        w,
    )
    return com, ee


def odometry_arrays(msg: Odometry):
    """(position_w, quaternion_wb, velocity_w, omega_b) tuples of floats of an Odometry."""
    pose, tw = msg.pose.pose, msg.twist.twist
    p = (pose.position.x, pose.position.y, pose.position.z)
    o = pose.orientation
    q = (o.x, o.y, o.z, o.w)
    v_w = quat_rotate(q, (tw.linear.x, tw.linear.y, tw.linear.z))
    w = (tw.angular.x, tw.angular.y, tw.angular.z)
    return p, q, v_w, w


def com_arrays_from_odometry(msg: Odometry, ee_offset_b=None):
    """COM (position_w, quaternion_wb, velocity_w, omega_b) from the COM odometry or, when
    ee_offset_b is given, from the end-effector odometry: p = p_ee - R r, v = v_ee - R (w x r)."""
    p, q, v, w = odometry_arrays(msg)
    if ee_offset_b is not None:
        r = tuple(float(x) for x in ee_offset_b)
        rp, rv = quat_rotate(q, r), quat_rotate(q, cross(w, r))
        p = (p[0] - rp[0], p[1] - rp[1], p[2] - rp[2])
        v = (v[0] - rv[0], v[1] - rv[1], v[2] - rv[2])
    return p, q, v, w


def state_from_arrays(rows, dtype=torch.float64, device=None) -> State:
    """A State of N vehicles from N tuples (p, q, v_w, omega_b) of floats. Rotor speeds are
    not observed (zero); `failed` is False."""
    kw = dict(dtype=dtype, device=device)
    n = len(rows)
    return State(
        position_w=torch.tensor([r[0] for r in rows], **kw),
        velocity_w=torch.tensor([r[2] for r in rows], **kw),
        quaternion_wb=torch.tensor([r[1] for r in rows], **kw),
        omega_b=torch.tensor([r[3] for r in rows], **kw),
        rotor_speed=torch.zeros(n, 4, **kw),
        failed=torch.zeros(n, dtype=torch.bool, device=device),
    )


def state_from_odometry(msg: Odometry, ee_offset_b=None, dtype=torch.float64, device=None) -> State:
    return state_from_arrays([com_arrays_from_odometry(msg, ee_offset_b)], dtype, device)


# ----------------------------------------------------------------------------- reference


def reference_message(
    goals,
    rate,
    stamp_ns: int,
    control_dt: float,
    joint: str = BASE_FRAME,
    out: MultiDOFJointTrajectory | None = None,
) -> MultiDOFJointTrajectory:
    """Reference of one vehicle: goals (H+1, 4) (x, y, z, yaw) at t + k dt and rate (4,)
    g'(t). Point 0 carries g(t) with velocities (v_d; angular z = yaw rate); points 1..H are
    the horizon (transforms only), time_from_start = k dt. out: a message of the same
    horizon to fill in place (the trajectory node reuses one)."""
    msg = (
        out
        if out is not None and len(out.points) == len(goals)
        else _reference_template(len(goals), control_dt)
    )
    set_stamp(msg.header.stamp, stamp_ns)
    if msg.header.frame_id != WORLD_FRAME:
        msg.header.frame_id = WORLD_FRAME
    if list(msg.joint_names) != [joint]:
        msg.joint_names = [joint]
    for pt, (x, y, z, yaw) in zip(msg.points, goals, strict=True):
        tf = pt.transforms[0]
        tf.translation.x, tf.translation.y, tf.translation.z = float(x), float(y), float(z)
        r = tf.rotation
        r.x, r.y, r.z, r.w = yaw_quaternion(float(yaw))
    tw = msg.points[0].velocities[0]
    tw.linear.x, tw.linear.y, tw.linear.z = (float(v) for v in rate[:3])
    tw.angular.z = float(rate[3])
    return msg


def _reference_template(points: int, control_dt: float) -> MultiDOFJointTrajectory:
    """A reference message of `points` points with their transforms, point 0's velocity and
    every time_from_start = k control_dt set (the values are filled per step)."""
    msg = MultiDOFJointTrajectory()
    pts = []
    for k in range(points):
        pt = MultiDOFJointTrajectoryPoint()
        pt.transforms = [Transform()]
        if k == 0:
            pt.velocities = [Twist()]
        sec, nanosec = divmod(int(round(k * control_dt * 1e9)), 1_000_000_000)
        pt.time_from_start.sec, pt.time_from_start.nanosec = sec, nanosec
        pts.append(pt)
    msg.points = pts
    return msg


def reference_arrays(msg: MultiDOFJointTrajectory):
    """(goals [(x, y, z, yaw)] * (H+1), rate (vx, vy, vz, yaw_rate)) of a reference message;
    the horizon yaws are unwrapped to be continuous from point 0."""
    if not msg.points or not msg.points[0].velocities:
        raise ValueError("reference message needs point 0 with velocities")
    goals = []
    prev = None
    for pt in msg.points:
        tf = pt.transforms[0]
        r = tf.rotation
        yaw = quaternion_yaw((r.x, r.y, r.z, r.w))
        if prev is not None:
            yaw = unwrap_near(yaw, prev)
        prev = yaw
        goals.append((tf.translation.x, tf.translation.y, tf.translation.z, yaw))
    tw = msg.points[0].velocities[0]
    return goals, (tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.z)


def window_from_reference(
    msg: MultiDOFJointTrajectory, horizon: int | None = None, dtype=torch.float64, device=None
) -> ReferenceWindow:
    """ReferenceWindow (batch 1) of a reference message, cut to `horizon` future points."""
    goals, rate = reference_arrays(msg)
    if horizon is not None:
        if len(goals) < horizon + 1:
            raise ValueError(f"reference has {len(goals) - 1} horizon points, {horizon} needed")
        goals = goals[: horizon + 1]
    kw = dict(dtype=dtype, device=device)
    return ReferenceWindow(torch.tensor([goals], **kw), torch.tensor([rate], **kw))


class Batch1Inputs:
    """A controller node's batch-1 inputs, written from the messages into preallocated
    numpy-backed staging tensors (dtype) and handed out as one fresh copy each (so a
    controller that keeps an input tensor keeps its own): `state(msg, ee_offset_b)` (the COM
    State of an odometry, as state_from_odometry), `window(msg)` (as window_from_reference,
    cut to `horizon`) and `time(t)`."""

    def __init__(self, horizon: int, dtype=torch.float64):
        self.horizon = horizon
        self._state = torch.zeros(1, 17, dtype=dtype)
        self._goals = torch.zeros(1, horizon + 1, 4, dtype=dtype)
        self._rate = torch.zeros(1, 4, dtype=dtype)
        self._time = torch.zeros(1, dtype=dtype)
        self._views = [t.numpy() for t in (self._state, self._goals, self._rate, self._time)]
        self._failed = torch.zeros(1, dtype=torch.bool)

    def state(self, msg: Odometry, ee_offset_b=None) -> State:
        p, q, v, w = com_arrays_from_odometry(msg, ee_offset_b)
        row = self._views[0][0]
        row[0:3], row[3:6], row[6:10], row[10:13] = p, v, q, w
        x = self._state.clone()
        return State(
            x[:, 0:3], x[:, 3:6], x[:, 6:10], x[:, 10:13], x[:, 13:17], self._failed.clone()
        )

    def window(self, msg: MultiDOFJointTrajectory) -> ReferenceWindow:
        goals, rate = reference_arrays(msg)
        if len(goals) < self.horizon + 1:
            raise ValueError(
                f"reference has {len(goals) - 1} horizon points, {self.horizon} needed"
            )
        self._views[1][0] = goals[: self.horizon + 1]
        self._views[2][0] = rate
        return ReferenceWindow(self._goals.clone(), self._rate.clone())

    def time(self, seconds: float) -> torch.Tensor:
        self._views[3][0] = seconds
        return self._time.clone()


# ----------------------------------------------------------------------------- wrench


def wrench_message(stamp_ns: int, wrench, out: WrenchStamped | None = None) -> WrenchStamped:
    """cmd_wrench: body frame, force.z = collective thrust (N), torque = moments (N m); out: a
    message to fill in place."""
    msg = out if out is not None else WrenchStamped()
    set_stamp(msg.header.stamp, stamp_ns)
    if msg.header.frame_id != BASE_FRAME:
        msg.header.frame_id = BASE_FRAME
    f, mx, my, mz = (float(x) for x in wrench)
    msg.wrench.force.z = f
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = mx, my, mz
    return msg


def wrench_values(msg: WrenchStamped):
    """(thrust, Mx, My, Mz) and the unused force components (fx, fy) of a command."""
    w = msg.wrench
    return ((w.force.z, w.torque.x, w.torque.y, w.torque.z), (w.force.x, w.force.y))
