"""Open-loop replay: an initial state and a table of wrench commands in, one state per physics
step out. This is how the dynamics are cross-checked against another simulator
(`ros2 run quad_sim simulate`, see quad_sim.simulate_cli). Pure: no ROS.

Files (SI units; world frame ENU, body frame FLU; the state is that of the centre of mass):

* STATE.json: an object with exactly these keys
  ``position`` [x, y, z] (m, world), ``quaternion`` [x, y, z, w] (body -> world, unit norm within
  1e-3, renormalised), ``velocity`` [vx, vy, vz] (m/s, world), ``angular_velocity`` [wx, wy, wz]
  (rad/s, body) and optionally ``rotor_speed`` [4 values in 0..Omega_max] (rad/s). Without
  ``rotor_speed`` the rotors start at the speeds that produce the first command in steady state,
  so Simple and Realistic dynamics start from the same wrench.
* CMDS.csv: header ``t,thrust,mx,my,mz`` (columns in any order, no others): time (s), collective
  thrust (N) along body z and body moments (N m). Each row is held until the next row's ``t``.
  Times must increase strictly and lie on the 100 Hz physics grid counted from the first row's t
  (which is the time of STATE.json; usually 0), so "held until the next row" is exact. The last
  row is held as long as the row before it (one physics step if there is only one row), so a
  50 Hz command stream t = 0, 0.02, ..., 2.98 is simulated up to t = 3.00; a duration overrides.
* STATES.csv: header ``t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz`` (optionally followed by the
  end-effector ``ex,ey,ez,evx,evy,evz``, world), one row per physics step including the initial
  state: t = t0, t0 + dt, ..., t0 + duration.

Malformed input raises ReplayError with the file, row and column (CSV rows are numbered like the
lines of the file: the header is row 1) or the JSON key.
"""

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from quad_sim.dynamics import DynamicsConfig, rotor_speeds_for, step
from quad_sim.state import make_plant, make_state, point_state
from quad_sim.vehicles import VehicleParams

COMMAND_COLUMNS = ("t", "thrust", "mx", "my", "mz")
STATE_COLUMNS = ("t", "px", "py", "pz", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz")
EE_COLUMNS = ("ex", "ey", "ez", "evx", "evy", "evz")
STATE_KEYS = {"position": 3, "quaternion": 4, "velocity": 3, "angular_velocity": 3}
OPTIONAL_STATE_KEYS = {"rotor_speed": 4}
QUATERNION_NORM_TOLERANCE = 1e-3
TIME_GRID_TOLERANCE = 1e-6
"""How far (s) a command time may be from the physics grid."""


class ReplayError(ValueError):
    """Malformed replay input (the message names the file and the row/column or key)."""


@dataclass(frozen=True)
class InitialState:
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    """(x, y, z, w), unit norm."""
    velocity: tuple[float, float, float]
    angular_velocity: tuple[float, float, float]
    rotor_speed: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Commands:
    t: np.ndarray
    """(K,) row times, s, strictly increasing."""
    wrench: np.ndarray
    """(K, 4) [thrust N, mx, my, mz N m]."""
    rows: tuple[int, ...] | None = None
    """Row number of each command in its file (for error messages)."""

    def row(self, k: int) -> int:
        return self.rows[k] if self.rows is not None else k + 2


@dataclass(frozen=True)
class ReplayResult:
    t: np.ndarray
    """(S + 1,) times of the states, s."""
    states: np.ndarray
    """(S + 1, 13 [+ 6]) columns of STATE_COLUMNS[1:] (and EE_COLUMNS)."""
    columns: tuple[str, ...]
    """Header of the written table (including 't')."""


# --------------------------------------------------------------------------- STATE.json
def parse_initial_state(data, source: str = "STATE.json") -> InitialState:
    """Validate a decoded STATE.json object."""
    if not isinstance(data, dict):
        raise ReplayError(f"{source}: expected a JSON object with keys {', '.join(STATE_KEYS)}")
    unknown = sorted(set(data) - set(STATE_KEYS) - set(OPTIONAL_STATE_KEYS))
    if unknown:
        raise ReplayError(
            f"{source}: unknown key(s) {unknown}; expected {', '.join(STATE_KEYS)} "
            f"and optionally rotor_speed"
        )
    values = {}
    for key, size in {**STATE_KEYS, **OPTIONAL_STATE_KEYS}.items():
        if key not in data:
            if key in STATE_KEYS:
                raise ReplayError(f"{source}: missing key '{key}' ({size} numbers)")
            continue
        raw = data[key]
        if not isinstance(raw, list) or len(raw) != size:
            raise ReplayError(
                f"{source}: key '{key}': expected a list of {size} numbers, got {raw!r}"
            )
        for i, v in enumerate(raw):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ReplayError(f"{source}: key '{key}'[{i}]: not a number: {v!r}")
            if not math.isfinite(v):
                raise ReplayError(f"{source}: key '{key}'[{i}]: not finite: {v!r}")
        values[key] = tuple(float(v) for v in raw)
    q = values["quaternion"]
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise ReplayError(
            f"{source}: key 'quaternion': not a unit quaternion (x, y, z, w): norm "
            f"{norm:.6g}, must be 1 within {QUATERNION_NORM_TOLERANCE:g}"
        )
    values["quaternion"] = tuple(v / norm for v in q)
    rotor = values.get("rotor_speed")
    if rotor is not None and min(rotor) < 0:
        raise ReplayError(
            f"{source}: key 'rotor_speed': rotor speeds must be >= 0, got {list(rotor)}"
        )
    return InitialState(**values)


def read_initial_state(path: str | Path) -> InitialState:
    path = Path(path)
    if not path.is_file():
        raise ReplayError(f"initial state file '{path}' does not exist")
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))  # a BOM is not a key
    except json.JSONDecodeError as err:
        raise ReplayError(
            f"{path}: invalid JSON at line {err.lineno} column {err.colno}: {err.msg}"
        ) from None
    except UnicodeDecodeError:
        raise ReplayError(f"{path}: not a text (UTF-8) file") from None
    return parse_initial_state(data, str(path))


# --------------------------------------------------------------------------- CMDS.csv
def parse_commands(text: str, source: str = "CMDS.csv") -> Commands:
    """Validate the text of a CMDS.csv file."""
    rows = list(csv.reader(io.StringIO(text)))
    numbered = [(i + 1, row) for i, row in enumerate(rows) if any(cell.strip() for cell in row)]
    if not numbered:
        raise ReplayError(f"{source}: empty file; expected the header {','.join(COMMAND_COLUMNS)}")
    header_row, header = numbered[0]
    header = [h.strip() for h in header]
    for name in COMMAND_COLUMNS:
        if name not in header:
            raise ReplayError(
                f"{source}: row {header_row}: missing column '{name}' (the header "
                f"must be {','.join(COMMAND_COLUMNS)})"
            )
    for col, name in enumerate(header):
        if name not in COMMAND_COLUMNS:
            raise ReplayError(
                f"{source}: row {header_row}, column {col + 1}: unexpected column "
                f"'{name}' (the header must be {','.join(COMMAND_COLUMNS)})"
            )
        if header.index(name) != col:
            raise ReplayError(f"{source}: row {header_row}: column '{name}' appears twice")
    data = numbered[1:]
    if not data:
        raise ReplayError(f"{source}: no command rows after the header")
    order = [header.index(name) for name in COMMAND_COLUMNS]
    table = np.empty((len(data), len(COMMAND_COLUMNS)))
    for r, (row_number, row) in enumerate(data):
        if len(row) != len(header):
            raise ReplayError(
                f"{source}: row {row_number}: expected {len(header)} values "
                f"({','.join(header)}), got {len(row)}"
            )
        for c, name in enumerate(COMMAND_COLUMNS):
            cell = row[order[c]].strip()
            try:
                value = float(cell)
            except ValueError:
                raise ReplayError(
                    f"{source}: row {row_number}, column '{name}': not a number: {cell!r}"
                ) from None
            if not math.isfinite(value):
                raise ReplayError(
                    f"{source}: row {row_number}, column '{name}': not finite: {cell!r}"
                )
            table[r, c] = value
        if r > 0 and table[r, 0] <= table[r - 1, 0]:
            raise ReplayError(
                f"{source}: row {row_number}, column 't': times must increase "
                f"strictly ({table[r, 0]:g} s after {table[r - 1, 0]:g} s)"
            )
    return Commands(
        t=table[:, 0].copy(), wrench=table[:, 1:].copy(), rows=tuple(n for n, _ in data)
    )


def read_commands(path: str | Path) -> Commands:
    path = Path(path)
    if not path.is_file():
        raise ReplayError(f"commands file '{path}' does not exist")
    try:
        text = path.read_text(encoding="utf-8-sig")  # a BOM is not part of column 't'
    except UnicodeDecodeError:
        raise ReplayError(f"{path}: not a text (UTF-8) file") from None
    return parse_commands(text, str(path))


MAX_STEPS_WITHOUT_CONFIRMATION = 100_000
"""Physics steps (1000 s) above which a replay nobody asked for is refused (check_time_unit)."""


def check_time_unit(
    commands: Commands, source: str = "CMDS.csv", dt: float = 0.01, duration: float | None = None
) -> None:
    """Refuse a replay of more than MAX_STEPS_WITHOUT_CONFIRMATION physics steps that nobody
    asked for (no --duration, no --time-unit): times that look like milliseconds (whole numbers
    at least 10 apart) are named as such; any other long span (e.g. 100000.5 s) must be
    confirmed with `simulate --time-unit s`."""
    t = commands.t
    if duration is not None or len(t) < 2:
        return
    gaps = np.diff(t)
    span_steps = (t[-1] - t[0] + float(np.median(gaps))) / dt
    if span_steps <= MAX_STEPS_WITHOUT_CONFIRMATION:
        return
    if np.all(t == np.round(t)) and float(np.median(gaps)) >= 10:
        raise ReplayError(
            f"{source}: column 't' looks like milliseconds ({t[0]:g}, {t[1]:g}, ... "
            f"{t[-1]:g}): read as seconds that is a {span_steps:,.0f}-step replay; times are in "
            "seconds: pass --time-unit ms to convert, or --time-unit s to confirm"
        )
    raise ReplayError(
        f"{source}: column 't' spans {t[-1] - t[0]:.10g} s ({t[0]:.10g} .. {t[-1]:.10g}), a "
        f"{span_steps:,.0f}-step replay (more than {MAX_STEPS_WITHOUT_CONFIRMATION * dt:g} s): "
        "pass --time-unit s to confirm, or --duration to simulate less"
    )


def command_steps(
    commands: Commands, dt: float, source: str = "CMDS.csv", duration: float | None = None
) -> tuple[np.ndarray, int]:
    """Physics step at which each row starts (K,), and the number of steps to simulate.

    Rows must lie on the physics grid counted from the first row's t; the default duration
    holds the last row as long as the row before it (one step for a single row)."""
    rel = (commands.t - commands.t[0]) / dt
    starts = np.rint(rel).astype(np.int64)
    off = np.abs(rel - starts) * dt > TIME_GRID_TOLERANCE
    if off.any():
        r = int(np.argmax(off))
        raise ReplayError(
            f"{source}: row {commands.row(r)}, column 't': {commands.t[r]:g} s is not on the "
            f"{1 / dt:g} Hz physics grid counted from the first row's t = {commands.t[0]:g} s "
            f"(multiples of {dt:g} s)"
        )
    if duration is None:
        last = int(starts[-1] - starts[-2]) if len(starts) > 1 else 1
        total = int(starts[-1]) + last
    else:
        if not (math.isfinite(duration) and duration > 0):
            raise ReplayError(f"duration must be positive, got {duration:g} s")
        total = round(duration / dt)
        if abs(total * dt - duration) > TIME_GRID_TOLERANCE or total < 1:
            raise ReplayError(f"duration {duration:g} s is not a whole number of {dt:g} s steps")
    return starts, total


# --------------------------------------------------------------------------- simulation
def replay(
    vehicle: VehicleParams,
    model: str,
    initial: InitialState,
    commands: Commands,
    duration: float | None = None,
    dtype=torch.float64,
    device="cpu",
    ee: bool = False,
    dt: float = 0.01,
    source: str = "CMDS.csv",
) -> ReplayResult:
    """Simulate one vehicle open loop under the commands, one state per physics step."""
    config = DynamicsConfig(model=model, dt=dt)
    starts, total = command_steps(commands, dt, source, duration)
    kw = dict(dtype=dtype, device=device)
    plant = make_plant(vehicle, 1, **kw)
    wrench = torch.as_tensor(commands.wrench, **kw)

    def vec(values):
        return torch.tensor([values], **kw)

    if initial.rotor_speed is not None:
        if max(initial.rotor_speed) > vehicle.max_rotor_speed:
            raise ReplayError(
                f"initial state: rotor_speed above Omega_max = "
                f"{vehicle.max_rotor_speed:g} rad/s of vehicle '{vehicle.name}'"
            )
        rotor = vec(initial.rotor_speed)
    else:
        rotor = rotor_speeds_for(plant, wrench[:1])
    state = make_state(
        vec(initial.position),
        vec(initial.velocity),
        vec(initial.quaternion),
        vec(initial.angular_velocity),
        rotor,
    )
    row_of_step = np.searchsorted(starts, np.arange(total), side="right") - 1
    offset = plant.ee_offset_b

    def row(s):
        cols = [s.position_w, s.quaternion_wb, s.velocity_w, s.omega_b]
        if ee:
            p = point_state(s, offset)
            cols += [p.position_w, p.velocity_w]
        return torch.cat(cols, 1)[0]

    out = [row(state)]
    for k in range(total):
        state = step(plant, state, wrench[row_of_step[k] : row_of_step[k] + 1], config)
        if bool(state.failed[0]):
            raise ReplayError(
                f"the simulated state became non-finite at t = "
                f"{commands.t[0] + (k + 1) * dt:.6g} s; no output written"
            )
        out.append(row(state))
    times = commands.t[0] + dt * np.arange(total + 1)
    columns = STATE_COLUMNS + (EE_COLUMNS if ee else ())
    return ReplayResult(times, torch.stack(out).cpu().double().numpy(), columns)


# --------------------------------------------------------------------------- STATES.csv
def format_states(result: ReplayResult, float32: bool = False) -> str:
    """CSV text of a replay: t rounded to 1 ns, states with round-trip precision."""
    fmt = (lambda v: f"{v:.9g}") if float32 else repr
    lines = [",".join(result.columns)]
    for t, values in zip(result.t, result.states, strict=True):
        lines.append(",".join([repr(round(float(t), 9))] + [fmt(float(v)) for v in values]))
    return "\n".join(lines) + "\n"


def write_states(path: str | Path, result: ReplayResult, float32: bool = False) -> None:
    Path(path).write_text(format_states(result, float32))


def read_states(path: str | Path) -> tuple[tuple[str, ...], np.ndarray]:
    """Header and (rows, columns) values of a STATES.csv file."""
    lines = Path(path).read_text().splitlines()
    header = tuple(h.strip() for h in lines[0].split(","))
    values = np.array([[float(v) for v in line.split(",")] for line in lines[1:] if line.strip()])
    return header, values.reshape(-1, len(header))
