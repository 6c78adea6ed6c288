"""Flight animations from run bags alone (pure: no rclpy): `analyze --animate` and the
benchmark's summary.

What is drawn (world frame ENU, m): per flight a 3-D panel with the vehicle (body axes, the four
rotors of the '+' frame at `arm_length` along body +-x and +-y, and for a vehicle with an
end-effector the rigid arm from the COM to `ee_offset`), its path over the last TRAIL_S s, the
reference g(t) of the `reference` topic (point 0, the goal of the tracked point) and its horizon
(points 1..H), and for ball catching the ball (`ball/odom`) and the catch point (the goal of the
current throw); beside them the position and yaw error of the tracked point over time (the
objective's errors, quad_eval.bag_metrics.score) with a cursor at the current time.

Frames: control step k (odometry stamped start + k dt) for k = 0, s, 2 s, ... (s = the stride
that plays the flight in real time at about `fps`). MP4 (H.264) through the ffmpeg binary the
PyPI package imageio-ffmpeg ships; GIF (Pillow) when that ffmpeg cannot be used.
"""

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from quad_eval.bag import read_bag, resolve
from quad_eval.bag_metrics import DEFAULT_NAMESPACE, episodes_of, score
from quad_sim.ball import make_throws, parse_task, task_episodes
from quad_sim.ros.conversions import odometry_arrays, reference_arrays, stamp_to_ns
from quad_sim.tasks import HORIZON

TRAIL_S = 2.0
"""Length of the vehicle's recent path drawn, s."""
AXIS_LENGTH = 0.15
"""Length of the drawn body axes, m."""
ROTOR_RADIUS = 0.05
"""Radius of the drawn rotor discs, m."""
SIZE = (960, 540)
"""Default frame size, pixels (width, height)."""
FPS = 25.0
"""Default frames per second (played in real time: every 2nd 50 Hz control step)."""
FORMATS = ("auto", "mp4", "gif")


@dataclass
class Flight:
    """One episode of one controller, sampled at every control step k = 0..steps (arrays of
    length S = steps + 1; NaN where the bag has no sample, e.g. after a failure)."""

    label: str
    """Panel title: the controller (prefixed with the bag's label beside other bags)."""
    task: str
    vehicle: str
    index: int
    """Episode index of the task."""
    control_dt: float
    """s."""
    position_w: np.ndarray
    """(S, 3) COM position, m (world)."""
    quaternion_wb: np.ndarray
    """(S, 4) attitude (x, y, z, w), body -> world."""
    arm_length: float
    """Rotor distance from the COM, m ('+' frame)."""
    ee_offset_b: tuple
    """End-effector position in the body frame, m ((0, 0, 0): none)."""
    goal_w: np.ndarray
    """(S, 3) reference g(t_k) of the tracked point (reference point 0), m (world)."""
    horizon_w: np.ndarray
    """(S, H, 3) reference horizon (points 1..H), m (world)."""
    reference_source: str
    """'recorded' (the bag's reference topic) or 'regenerated' (none in the bag: from the
    episode's (task, seed, index, purpose), as the trajectory node computes it)."""
    pos_error: np.ndarray
    """(S,) |position error| of the tracked point, m (NaN at k = 0 and after a failure)."""
    yaw_error: np.ndarray
    """(S,) |yaw error|, rad."""
    status: str
    ball_w: np.ndarray | None = None
    """(S, 3) ball position, m (world), from its throw until it crosses the catch height (NaN
    after); None: not ball catching."""
    throw_index: np.ndarray | None = None
    """(S,) index of the throw in flight."""

    @property
    def steps(self) -> int:
        return self.position_w.shape[0] - 1

    @property
    def times(self) -> np.ndarray:
        """(S,) time since the episode start, s."""
        return np.arange(self.steps + 1) * self.control_dt


# ----------------------------------------------------------------------------- geometry
def rotation_matrix(q) -> np.ndarray:
    """(..., 3, 3) body -> world rotation of unit quaternions (..., 4) (x, y, z, w)."""
    q = np.asarray(q, dtype=np.float64)
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


@dataclass
class VehicleGeometry:
    """The drawn vehicle in the world frame, m."""

    com: np.ndarray
    """(3,) centre of mass."""
    rotors: np.ndarray
    """(4, 3) rotor centres: body +x, +y, -x, -y at arm length ('+' frame)."""
    discs: np.ndarray
    """(4, M, 3) rotor disc outlines (in the body x-y plane)."""
    axes: np.ndarray
    """(3, 3) tips of the body x, y, z axes (AXIS_LENGTH from the COM)."""
    ee: np.ndarray | None
    """(3,) end-effector (None: the vehicle has none)."""


def vehicle_geometry(
    position_w, quaternion_wb, arm_length: float, ee_offset_b=(0.0, 0.0, 0.0), disc_points: int = 17
) -> VehicleGeometry:
    """The vehicle at `position_w` (3,) m with attitude `quaternion_wb` (x, y, z, w)."""
    p = np.asarray(position_w, dtype=np.float64)
    r = rotation_matrix(quaternion_wb)
    l = arm_length  # noqa: E741
    rotors_b = np.array([[l, 0, 0], [0, l, 0], [-l, 0, 0], [0, -l, 0]])
    a = np.linspace(0, 2 * np.pi, disc_points)
    circle_b = ROTOR_RADIUS * np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)
    discs_b = rotors_b[:, None] + circle_b[None]
    ee = None if not any(ee_offset_b) else p + r @ np.asarray(ee_offset_b, dtype=np.float64)
    return VehicleGeometry(p, p + rotors_b @ r.T, p + discs_b @ r.T, p + AXIS_LENGTH * r.T, ee)


def frame_steps(steps: int, control_dt: float, fps: float = FPS) -> tuple[list[int], float]:
    """(control steps drawn, frames per second played in real time): every s-th step, s the
    integer nearest 1 / (fps dt) (at least 1), and the last step always."""
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps}")
    stride = max(1, round(1.0 / (fps * control_dt)))
    ks = list(range(0, steps + 1, stride))
    if ks[-1] != steps:
        ks.append(steps)
    return ks, 1.0 / (stride * control_dt)


# ----------------------------------------------------------------------------- from a bag
def _by_step(msgs, start_ns: int, dt_ns: int, steps: int) -> dict:
    """control step k -> message of the stamp start + k dt (the last one recorded wins)."""
    out = {}
    for _, msg in msgs:
        k, rem = divmod(stamp_to_ns(msg.header.stamp) - start_ns, dt_ns)
        if rem == 0 and 0 <= k <= steps:
            out[int(k)] = msg
    return out


def _hold(values: np.ndarray, have: np.ndarray) -> np.ndarray:
    """VALUES with each row that is not `have` replaced by the last one that is (or the first
    one that is, before it)."""
    idx = np.where(have, np.arange(len(have)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.argmax(have)) if have.any() else 0
    idx[idx < 0] = first
    return values[idx]


def flight_of(rec, reference_msgs=(), ball_msgs=(), label: str | None = None) -> Flight:
    """The Flight of one episode record (quad_eval.bag_metrics.EpisodeRecord) and the bag's
    `reference` and `ball/odom` messages ((log_ns, msg) pairs of any episodes)."""
    s = rec.start
    steps, dt = int(s["steps"]), float(s["control_dt"])
    start_ns, dt_ns = int(s["start_ns"]), int(round(dt * 1e9))
    n = steps + 1
    pos = np.full((n, 3), np.nan)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    for k, (p, q, _, _) in rec.odom.items():
        if 0 <= k <= steps and all(math.isfinite(v) for v in (*p, *q)):
            pos[k], quat[k] = p, q
    refs = _by_step(reference_msgs, start_ns, dt_ns, steps)
    if refs:
        rows = {k: np.array(reference_arrays(m)[0])[:, :3] for k, m in refs.items()}
        h = max(len(r) for r in rows.values()) - 1
        goals = np.full((n, h + 1, 3), np.nan)
        for k, r in rows.items():
            goals[k, : len(r)] = r
        goals = _hold(goals, np.array([k in rows for k in range(n)]))
        source = "recorded"
    else:  # no reference topic in the bag: the trajectory node's window of the same episode
        traj = task_episodes(
            s["task"], s["seed"], [s["index"]], s.get("purpose", "eval"), dtype=torch.float64
        ).trajectory
        t = torch.arange(n, dtype=torch.float64) * dt
        goals = np.stack(
            [traj.window(t[k : k + 1], HORIZON, dt).goals[0, :, :3].numpy() for k in range(n)]
        )
        source = "regenerated"
    if rec.status in ("completed", "failed", "incomplete") and rec.odom:
        history = score([rec]).error_history[0].numpy()  # control step k scored at t_{k+1}
        errors = np.concatenate((np.full((1, 2), np.nan), history), 0)[:n]
    else:
        errors = np.full((n, 2), np.nan)
    params = s["vehicle_params"]
    flight = Flight(
        label or rec.label,
        s["task"],
        s["vehicle"],
        int(s["index"]),
        dt,
        pos,
        quat,
        float(params["arm_length"]),
        tuple(params.get("ee_offset", (0, 0, 0))),
        goals[:, 0],
        goals[:, 1:],
        source,
        errors[:, 0],
        errors[:, 1],
        rec.status,
    )
    config = parse_task(s["task"])
    if config is not None:
        throws = make_throws(config, s["seed"], [s["index"]], s.get("purpose", "eval"))
        balls = _by_step(ball_msgs, start_ns, dt_ns, steps)
        ball = np.full((n, 3), np.nan)
        throw = np.zeros(n, dtype=np.int64)
        for k in range(n):
            want, _, throw[k] = throws.ball_at(k * dt)
            if k * dt > throws.crossing_time[throw[k]] + 1e-9:
                continue  # past the catch height: caught or missed, not drawn
            ball[k] = odometry_arrays(balls[k])[0] if k in balls else want[0]
        flight.ball_w, flight.throw_index = ball, throw
    return flight


def _episodes_text(records) -> str:
    by_label = {}
    for r in records:
        by_label.setdefault(r.label, []).append(int(r.start["index"]))
    return "; ".join(f"{label}: {_ranges(sorted(set(ix)))}" for label, ix in by_label.items())


def _ranges(ix: list[int]) -> str:
    parts, i = [], 0
    while i < len(ix):
        j = i
        while j + 1 < len(ix) and ix[j + 1] == ix[j] + 1:
            j += 1
        parts.append(str(ix[i]) if i == j else f"{ix[i]}..{ix[j]}")
        i = j + 1
    return ", ".join(parts)


def select_records(
    records, episode: int | None = None, controllers=None, bag="", require_all: bool = True
) -> list:
    """The records of episode index `episode` (None: the first the bag holds) of each
    controller label in `controllers` (None: every one, in the bag's order; require_all=False:
    those of them the bag holds, at least one). ValueError (one line naming what the bag
    holds) when one is missing."""
    if not records:
        raise ValueError(f"bag '{bag}' holds no episode")
    labels = list(dict.fromkeys(r.label for r in records))
    if controllers:
        unknown = [c for c in controllers if c not in labels]
        if unknown and (require_all or len(unknown) == len(controllers)):
            raise ValueError(
                f"--controllers: bag '{bag}' has no controller "
                f"{', '.join(unknown)} (it holds {', '.join(labels)})"
            )
        labels = [c for c in controllers if c in labels]
    chosen = [r for r in records if r.label in labels]
    if episode is None:
        episode = min(int(r.start["index"]) for r in chosen)
    picked = []
    for label in labels:
        mine = [r for r in chosen if r.label == label and int(r.start["index"]) == episode]
        if not mine:
            raise ValueError(
                f"--episode {episode}: bag '{bag}' has no episode {episode} of "
                f"{label} (it holds episodes {_episodes_text(chosen)})"
            )
        picked.append(mine[0])
    return picked


def _messages_near(path: Path, topics: list[str], records) -> dict:
    """topic -> [(log_ns, msg)] of `topics` logged during the records' episodes (from the
    start to the end event), read through rosbags' index so that a long bag is not
    deserialized whole; a bag it cannot index (an unclosed one) is read whole
    (quad_eval.bag.read_bag)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    out = {t: [] for t in topics}
    try:
        store = get_typestore(Stores.ROS2_JAZZY)
        with Reader(path) as reader:
            conns = [c for c in reader.connections if c.topic in out]
            for rec in records:
                stop = min(rec.last_log, 2**62) + 1
                for conn, log_ns, raw in reader.messages(
                    connections=conns, start=rec.start_log, stop=stop
                ):
                    out[conn.topic].append((log_ns, store.deserialize_cdr(raw, conn.msgtype)))
    except Exception:  # noqa: BLE001 - rosbags raises several types; read_bag names the damage
        bag = read_bag(path, topics=topics)
        out = {t: bag.get(t) for t in topics}
    return out


def load_flights(
    bag_path,
    namespace: str = DEFAULT_NAMESPACE,
    episode: int | None = None,
    controllers=None,
    bag_label: str | None = None,
    require_all: bool = True,
) -> list[Flight]:
    """The flights of episode index `episode` (None: the bag's first) of each controller in
    `controllers` (None: all; select_records) of one bag; labels prefixed 'BAG_LABEL: ' when
    given. The odometry and episode events are read with every check of quad_eval.bag;
    the reference and ball only around the chosen episodes. Raises quad_eval.bag.BagError (an
    unreadable bag) or ValueError (no such episode or controller)."""
    bag = read_bag(bag_path, topics=[resolve(namespace, t) for t in ("odom", "episode")])
    records = select_records(
        episodes_of(bag, namespace), episode, controllers, bag.path, require_all
    )
    ref_topic, ball_topic = resolve(namespace, "reference"), resolve(namespace, "ball/odom")
    near = _messages_near(bag.path, [ref_topic, ball_topic], records)
    return [
        flight_of(
            r, near[ref_topic], near[ball_topic], f"{bag_label}: {r.label}" if bag_label else None
        )
        for r in records
    ]


# ----------------------------------------------------------------------------- drawing
def scene_limits(flights: list[Flight], margin: float = 0.25, min_span: float = 0.6):
    """((lo, hi) x, y, z) m covering every reference, horizon and ball, every start position
    (a hover episode starts up to 2 m from its goal), and the vehicle path where it stays
    within 1 m of those (a diverged flight does not shrink the view)."""
    ref = [f.goal_w for f in flights] + [f.horizon_w.reshape(-1, 3) for f in flights]
    ref += [f.ball_w for f in flights if f.ball_w is not None]
    ref += [f.position_w[:1] for f in flights]
    ref = np.concatenate(ref)
    ref = ref[np.isfinite(ref).all(1)]
    lo, hi = ref.min(0), ref.max(0)
    path = np.concatenate([f.position_w for f in flights])
    path = path[np.isfinite(path).all(1)]
    path = path[((path >= lo - 1.0) & (path <= hi + 1.0)).all(1)]
    if len(path):
        lo, hi = np.minimum(lo, path.min(0)), np.maximum(hi, path.max(0))
    lo, hi = lo - margin, hi + margin
    centre, span = (lo + hi) / 2, np.maximum(hi - lo, min_span)
    return [(float(c - w / 2), float(c + w / 2)) for c, w in zip(centre, span, strict=True)]


def _safe(values, cap):
    finite = values[np.isfinite(values)]
    top = float(finite.max()) if finite.size else 1.0
    return min(max(top * 1.08, 1e-3), cap)


def check_flights(flights: list[Flight]):
    """ValueError unless there are flights, all of one control period."""
    if not flights:
        raise ValueError("no flight to animate")
    dts = {f.control_dt for f in flights}
    if len(dts) > 1:
        raise ValueError(
            f"flights of different control periods {sorted(dts)} s cannot be animated together"
        )


class FlightFigure:
    """The figure of one or several flights of equal control period; `draw(i)` draws frame i
    (control step `steps[i]`) and returns it as an (H, W, 3) uint8 image."""

    def __init__(self, flights: list[Flight], fps: float = FPS, size=SIZE, title: str = ""):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        check_flights(flights)
        self.flights = flights
        self.dt = flights[0].control_dt
        self.steps, self.fps = frame_steps(max(f.steps for f in flights), self.dt, fps)
        self.size = (int(size[0]) // 2 * 2, int(size[1]) // 2 * 2)  # H.264 needs even sizes
        w, h = self.size
        dpi = 100
        small = h < 450
        plt.rcParams.update({"font.size": 7 if small else 8})
        fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        self.fig = fig
        n = len(flights)
        cols = n if n <= 3 else (2 if n == 4 else 3)  # 3 flights: one row, no empty cell
        rows = math.ceil(n / cols)
        outer = fig.add_gridspec(
            1,
            2,
            width_ratios=(1.7 if n == 1 else 2.8, 1.0),
            left=0.0,
            right=0.98,
            bottom=0.11,
            top=0.92,
            wspace=0.2,
        )
        left = outer[0].subgridspec(rows, cols, wspace=0.15, hspace=0.05)  # z ticks clear
        right = outer[1].subgridspec(2, 1, hspace=0.12)
        lims = scene_limits(flights)
        self.dynamic = []
        self.panels = [
            self._panel(
                fig.add_subplot(left[i // cols, i % cols], projection="3d"), f, lims, f"C{i}"
            )
            for i, f in enumerate(flights)
        ]
        ax_p, ax_y = fig.add_subplot(right[0]), fig.add_subplot(right[1])
        ax_p.sharex(ax_y)
        t_end = max(f.steps for f in flights) * self.dt
        for i, f in enumerate(flights):
            ax_p.plot(f.times, f.pos_error, color=f"C{i}", lw=1.0, label=f.label)
            ax_y.plot(f.times, f.yaw_error, color=f"C{i}", lw=1.0, label=f.label)
        ax_p.set_ylim(0, _safe(np.concatenate([f.pos_error for f in flights]), 3.0))
        ax_y.set_ylim(0, _safe(np.concatenate([f.yaw_error for f in flights]), math.pi))
        ax_y.set_xlim(0, t_end)
        ax_p.set_ylabel("position error (m)")
        ax_y.set_ylabel("yaw error (rad)")
        ax_y.set_xlabel("time (s)")
        ax_p.tick_params(labelbottom=False)
        for ax in (ax_p, ax_y):
            ax.grid(alpha=0.3)
        ax_p.legend(loc="upper right", fontsize="small", framealpha=0.8)
        self.cursors = [ax.axvline(0.0, color="k", lw=0.8, animated=True) for ax in (ax_p, ax_y)]
        self.dynamic += self.cursors
        f0 = flights[0]
        heading = title or f"{f0.task}, {f0.vehicle}, episode {f0.index}"
        fig.text(0.01, 0.97, heading, ha="left", va="top", fontsize="large")
        self.clock = fig.text(0.99, 0.97, "", ha="right", va="top", fontsize="large", animated=True)
        self.dynamic.append(self.clock)
        handles = self.panels[0]["legend"]
        fig.legend(
            handles,
            [a.get_label() for a in handles],
            loc="lower left",
            ncols=len(handles),
            fontsize="small",
            frameon=False,
            bbox_to_anchor=(0.0, 0.0),
        )
        fig.canvas.draw()
        self.background = fig.canvas.copy_from_bbox(fig.bbox)
        self.drawn = []
        """(step, [COM position drawn per flight]) of every frame drawn."""

    def _panel(self, ax, f: Flight, lims, color) -> dict:
        from matplotlib.ticker import MaxNLocator

        ax.set_xlim(*lims[0])
        ax.set_ylim(*lims[1])
        ax.set_zlim(*lims[2])
        ax.set_box_aspect([hi - lo for lo, hi in lims], zoom=0.9)  # equal scale on all axes
        for axis, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", strict=True):
            axis.set_major_locator(MaxNLocator(3))
            axis.set_label_text(f"{name} (m)")
            axis.labelpad = -2
        ax.tick_params(pad=-1, labelsize="small")
        ax.set_title(
            f.label + ("" if f.status == "completed" else f" ({f.status})"),
            color=color,
            y=1.0,
            pad=10,
        )
        g = f.goal_w
        (ref,) = ax.plot(
            g[:, 0],
            g[:, 1],
            g[:, 2],
            "--",
            color="0.55",
            lw=0.8,
            label="reference g(t)" if f.ball_w is None else "goal (catch points)",
        )

        def line(*style, **kw):
            (art,) = ax.plot([], [], [], *style, animated=True, **kw)
            self.dynamic.append(art)
            return art

        p = {"ax": ax, "flight": f}
        p["trail"] = line("-", color=color, lw=1.2, label=f"path (last {TRAIL_S:g} s)")
        p["horizon"] = line("o", color="tab:orange", ms=2.0, label="horizon")
        p["goal"] = line("*", color="tab:orange", ms=7, label="g(t)")
        p["arms"] = [line("-", color="k", lw=1.4) for _ in range(2)]
        p["discs"] = [line("-", color="0.3", lw=0.8) for _ in range(4)]
        p["axes"] = [line("-", color=c, lw=1.4) for c in ("tab:red", "tab:green", "tab:blue")]
        p["com"] = line("o", color="k", ms=2.5, label="vehicle (body x y z: r g b)")
        legend = [ref, p["horizon"], p["goal"], p["trail"], p["com"]]
        if any(f.ee_offset_b):
            p["arm"] = line("-", color="tab:purple", lw=1.6)
            p["ee"] = line("o", color="tab:purple", ms=3.5, label="end-effector")
            legend.append(p["ee"])
        if f.ball_w is not None:
            p["ball"] = line("o", color="tab:red", ms=5, label="ball")
            p["ball_trail"] = line(":", color="tab:red", lw=0.8)
            legend.append(p["ball"])
            p["goal"].set_label("catch point")
            p["goal"].set_marker("X")
        p["legend"] = legend
        return p

    def _update(self, p: dict, k: int):
        f = p["flight"]
        k = min(k, f.steps)
        have = np.isfinite(f.position_w[: k + 1]).all(1)
        last = int(np.flatnonzero(have)[-1]) if have.any() else None
        lo = max(0, k - int(round(TRAIL_S / f.control_dt)))
        trail = f.position_w[lo : k + 1]
        _set_3d(p["trail"], trail[:, 0], trail[:, 1], trail[:, 2])
        hz = f.horizon_w[k]
        _set_3d(p["horizon"], hz[:, 0], hz[:, 1], hz[:, 2])
        g = f.goal_w[k]
        _set_3d(p["goal"], [g[0]], [g[1]], [g[2]])
        if f.ball_w is not None:
            b = f.ball_w[k]
            _set_3d(p["ball"], [b[0]], [b[1]], [b[2]])
            since = np.flatnonzero(f.throw_index[: k + 1] == f.throw_index[k])
            bt = f.ball_w[since]
            _set_3d(p["ball_trail"], bt[:, 0], bt[:, 1], bt[:, 2])
        if last is None:
            return None
        v = vehicle_geometry(f.position_w[last], f.quaternion_wb[last], f.arm_length, f.ee_offset_b)
        for art, (a, b) in zip(p["arms"], ((0, 2), (1, 3)), strict=True):
            seg = v.rotors[[a, b]]
            _set_3d(art, seg[:, 0], seg[:, 1], seg[:, 2])
        for art, d in zip(p["discs"], v.discs, strict=True):
            _set_3d(art, d[:, 0], d[:, 1], d[:, 2])
        for art, tip in zip(p["axes"], v.axes, strict=True):
            _set_3d(art, [v.com[0], tip[0]], [v.com[1], tip[1]], [v.com[2], tip[2]])
        _set_3d(p["com"], [v.com[0]], [v.com[1]], [v.com[2]])
        if v.ee is not None:
            _set_3d(p["arm"], [v.com[0], v.ee[0]], [v.com[1], v.ee[1]], [v.com[2], v.ee[2]])
            _set_3d(p["ee"], [v.ee[0]], [v.ee[1]], [v.ee[2]])
        return v.com

    def draw(self, i: int) -> np.ndarray:
        k = self.steps[i]
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        coms = [self._update(p, k) for p in self.panels]
        t = k * self.dt
        for c in self.cursors:
            c.set_xdata([t, t])
        self.clock.set_text(f"t = {t:5.2f} s")
        for art in self.dynamic:
            self.fig.draw_artist(art)
        self.drawn.append((k, coms))
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    def close(self):
        import matplotlib.pyplot as plt

        plt.close(self.fig)


# ----------------------------------------------------------------------------- encoding
def ffmpeg_exe() -> str | None:
    """The ffmpeg binary of imageio-ffmpeg (None: not installed or not runnable here)."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError, OSError):
        return None


def output_format(fmt: str = "auto") -> str:
    """'mp4' or 'gif' for FORMATS' `fmt` ('auto': mp4 when imageio-ffmpeg's ffmpeg is
    available, else gif); asking for mp4 without it is a ValueError."""
    if fmt not in FORMATS:
        raise ValueError(f"animation format must be one of {FORMATS}, got '{fmt}'")
    if fmt == "gif":
        return "gif"
    if ffmpeg_exe() is None:
        if fmt == "mp4":
            raise ValueError(
                "MP4 needs the ffmpeg of the PyPI package imageio-ffmpeg "
                "(pip install imageio-ffmpeg); use --animation-format gif"
            )
        return "gif"
    return "mp4"


@dataclass
class AnimationResult:
    path: Path
    frames: int
    size: tuple
    """(width, height) pixels."""
    fps: float
    seconds: float
    """Wall time of rendering and encoding, s."""


def render(
    flights: list[Flight],
    path,
    fps: float = FPS,
    size=SIZE,
    title: str = "",
    figure: FlightFigure | None = None,
) -> AnimationResult:
    """Write the animation of `flights` (side by side) to PATH: MP4 (H.264, yuv420p) through
    imageio-ffmpeg for a '.mp4' path, GIF (Pillow) for '.gif'."""
    t0 = time.perf_counter()
    path = Path(path)
    fig = figure or FlightFigure(flights, fps, size, title)
    try:
        n = len(fig.steps)
        if path.suffix == ".mp4":
            import imageio_ffmpeg

            writer = imageio_ffmpeg.write_frames(
                str(path),
                fig.size,
                fps=fig.fps,
                codec="libx264",
                macro_block_size=2,
                quality=6,
                output_params=["-movflags", "+faststart"],
            )
            writer.send(None)
            try:
                for i in range(n):
                    writer.send(fig.draw(i))
            finally:
                writer.close()
        elif path.suffix == ".gif":
            from PIL import Image

            frames = [
                Image.fromarray(fig.draw(i)).quantize(64, method=Image.Quantize.FASTOCTREE)
                for i in range(n)
            ]
            frames[0].save(
                path,
                save_all=True,
                append_images=frames[1:],
                loop=0,
                duration=round(1000 / fig.fps),
                optimize=False,
            )
        else:
            raise ValueError(f"animation '{path}': the file name must end in .mp4 or .gif")
    finally:
        if figure is None:
            fig.close()
    return AnimationResult(path, n, fig.size, fig.fps, time.perf_counter() - t0)


@dataclass(frozen=True)
class AnimationRequest:
    """What `write_report` animates: the flights (load_flights), the frame rate (frames/s,
    played in real time), the size (pixels) and the format (FORMATS)."""

    flights: list
    fps: float = FPS
    size: tuple = SIZE
    fmt: str = "auto"

    def __post_init__(self):
        check_flights(self.flights)
        frame_steps(1, self.flights[0].control_dt, self.fps)  # a positive fps

    def file_name(self) -> str:
        f = self.flights[0]
        return f"flight_{f.task}_episode{f.index}.{output_format(self.fmt)}"


def _set_3d(artist, xs, ys, zs) -> None:
    """Line3D.set_data_3d with float arrays (matplotlib's 3-D draw needs arrays, not lists)."""
    artist.set_data_3d(*(np.asarray(v, dtype=np.float64) for v in (xs, ys, zs)))
