"""Gain sets of the geometric controller: a frozen dataclass, YAML files with metadata.

A gains file is YAML:

```yaml
name: GC-Opt-Liss-FF
vehicle: quadrotor          # the vehicle the gains were tuned for (checked on load)
mode: ff                    # reference information: ff | none | pid
ff_derivatives: full        # optional: what w_d, dw_d differentiate: full (default) | reference
                            #   | zero (w_d = dw_d = 0, the authors' GC-None)
pid_style: project          # optional, mode pid only: project (default; position integral with
                            #   anti-windup) | authors (position and attitude integrals, no
                            #   anti-windup)
gains: {kp_xy: .., kp_z: .., kv_xy: .., kv_z: .., kR_xy: .., kR_z: .., kw_xy: .., kw_z: ..,
        ki_xy: .., ki_z: ..,       # ki_* only required for mode pid (default 0)
        ki_R_xy: .., ki_R_z: ..}   # ki_R_* only required for pid_style authors (default 0)
metadata: {task: .., dynamics: .., dr: .., study: .., trial: .., objective: .., command: ..,
           commit: .., date: .., ...}
```

Shipped sets live in `quad_gc/config/gains/<vehicle>/<NAME>.yaml` and are found by NAME (see
`find_gains`): the installed share directory (ament index) first, then the source tree.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from quad_gc.geometric import FF_DERIVATIVES, PID_STYLES
from quad_sim.vehicles import vehicle_mismatch
from quad_sim.yaml_files import load_yaml_file

MODES = ("ff", "none", "pid")
"""Reference information: 'ff' (horizon feedforward), 'none' (g, g' only), 'pid' (integral)."""

GAIN_NAMES = ("kp_xy", "kp_z", "kv_xy", "kv_z", "kR_xy", "kR_z", "kw_xy", "kw_z")
"""The 8 tuned gains of every mode."""
INTEGRAL_GAIN_NAMES = ("ki_xy", "ki_z")
"""Integral gains (mode 'pid' only)."""
ATTITUDE_INTEGRAL_GAIN_NAMES = ("ki_R_xy", "ki_R_z")
"""Attitude-integral gains (mode 'pid', pid_style 'authors' only)."""
ALL_GAIN_NAMES = GAIN_NAMES + INTEGRAL_GAIN_NAMES + ATTITUDE_INTEGRAL_GAIN_NAMES

SEARCH_RANGES = {
    "kp_xy": (0.0, 50.0),
    "kp_z": (0.0, 50.0),
    "kv_xy": (0.0, 20.0),
    "kv_z": (0.0, 20.0),
    "kR_xy": (0.0, 1000.0),
    "kR_z": (0.0, 20.0),
    "kw_xy": (0.0, 200.0),
    "kw_z": (0.0, 10.0),
}
"""Optuna search ranges of SPEC.md."""
INTEGRAL_SEARCH_RANGES = {"ki_xy": (0.0, 50.0), "ki_z": (0.0, 50.0)}
"""Search ranges of the integral gains (not in SPEC.md; chosen as the kp range)."""
ATTITUDE_INTEGRAL_SEARCH_RANGES = {"ki_R_xy": (0.0, 1000.0), "ki_R_z": (0.0, 20.0)}
"""Search ranges of the authors' attitude-integral gains (1/s^3; not in SPEC.md): those of
kR_xy and kR_z. The loop s^3 + kw s^2 + kR s + ki_R is stable only for ki_R < kw kR: in roll and
pitch kw_xy kR_xy reaches 2e5 (2e4 for GC-Opt-Liss-PID), so 1000 (issue 22) keeps the search
well inside; in yaw kw_z kR_z <= 200 (kR_z <= 20, kw_z <= 10), so 1000 would make most of the
interval unstable, and kR_z's range, 20, scales it as kR_xy's 1000 does roll and pitch."""


def tuned_gain_names(mode: str, pid_style: str = "project") -> tuple[str, ...]:
    """The gains a set of this mode and pid_style has (and tuning searches)."""
    pid = mode == "pid"
    return (
        GAIN_NAMES
        + (INTEGRAL_GAIN_NAMES if pid else ())
        + (ATTITUDE_INTEGRAL_GAIN_NAMES if pid and pid_style == "authors" else ())
    )


@dataclass(frozen=True)
class GainSet:
    """Diagonal gains, x = y matched. Position gains are in acceleration units (multiplied by the
    nominal mass in the law), attitude gains in angular-acceleration units (multiplied by J)."""

    kp_xy: float
    """Position gain, 1/s^2."""
    kp_z: float
    kv_xy: float
    """Velocity gain, 1/s."""
    kv_z: float
    kR_xy: float
    """Attitude gain, 1/s^2 (angular acceleration per rad of e_R)."""
    kR_z: float
    kw_xy: float
    """Angular-rate gain, 1/s."""
    kw_z: float
    ki_xy: float = 0.0
    """Integral gain on the position error, 1/s^3 (mode 'pid')."""
    ki_z: float = 0.0
    ki_R_xy: float = 0.0
    """Integral gain on the attitude error, 1/s^3 (angular acceleration per rad s of int(e_R);
    mode 'pid', pid_style 'authors')."""
    ki_R_z: float = 0.0
    mode: str = "ff"
    """Reference information the controller uses: 'ff', 'none' or 'pid'."""
    pid_style: str = "project"
    """Integrals of mode 'pid' (quad_gc.geometric): 'project' (position integral with
    anti-windup) or 'authors' (position and attitude integrals, no anti-windup)."""
    ff_derivatives: str = "full"
    """What w_d and dw_d differentiate: the desired force with its feedback terms ('full', Lee
    et al.), the reference's jerk and snap alone ('reference'), or nothing ('zero': w_d = dw_d
    = 0, the authors' GC-None); quad_gc.geometric."""
    vehicle: str = "quadrotor"
    """Vehicle the set was tuned for."""
    name: str = "unnamed"
    metadata: dict = field(default_factory=dict, compare=False, hash=False)
    """Provenance: task, dynamics, dr, study, trial, objective, command, commit, date, ..."""

    def __post_init__(self):
        check_gains(self, source=f"gain set '{self.name}'")

    def values(self) -> dict:
        """The gains as {name: value} (8 gains, plus the integral gains for 'pid', plus the
        attitude-integral gains for pid_style 'authors')."""
        return {k: float(getattr(self, k)) for k in tuned_gain_names(self.mode, self.pid_style)}

    def with_values(self, **values) -> "GainSet":
        return dataclasses.replace(self, **values)


def _is_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


def check_gains(gains: GainSet, source: str) -> None:
    for key in ALL_GAIN_NAMES:
        value = getattr(gains, key)
        if not _is_number(value):
            raise ValueError(f"{source}: gain '{key}' must be a finite number, got {value!r}")
        if value < 0:
            raise ValueError(f"{source}: gain '{key}' must be non-negative, got {value}")
    if gains.mode not in MODES:
        raise ValueError(f"{source}: key 'mode' must be one of {MODES}, got {gains.mode!r}")
    if gains.ff_derivatives not in FF_DERIVATIVES:
        raise ValueError(
            f"{source}: key 'ff_derivatives' must be one of {FF_DERIVATIVES}, got "
            f"{gains.ff_derivatives!r}"
        )
    check_pid_style(gains.pid_style, gains.mode, source)


def check_pid_style(pid_style, mode: str, source: str) -> None:
    """ValueError naming `source` unless pid_style is one of PID_STYLES and fits the mode."""
    if pid_style not in PID_STYLES:
        raise ValueError(
            f"{source}: key 'pid_style' must be one of {PID_STYLES}, got {pid_style!r}"
        )
    if pid_style != "project" and mode != "pid":
        raise ValueError(
            f"{source}: key 'pid_style' {pid_style!r} needs mode 'pid', got mode {mode!r}"
        )


def gains_to_dict(gains: GainSet) -> dict:
    out = {
        "name": gains.name,
        "vehicle": gains.vehicle,
        "mode": gains.mode,
        "ff_derivatives": gains.ff_derivatives,
    }
    if gains.mode == "pid":
        out["pid_style"] = gains.pid_style
    return {**out, "gains": gains.values(), "metadata": dict(gains.metadata)}


def save_gains(gains: GainSet, path: str | Path, header: str | None = None) -> Path:
    """Write a gains YAML (with an optional comment header)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(gains_to_dict(gains), sort_keys=False, width=100)
    if header:
        text = "".join(f"# {line}\n" for line in header.splitlines()) + text
    path.write_text(text)
    return path


def gains_from_dict(data, source: str, vehicle_name: str | None = None) -> GainSet:
    """A GainSet from the parsed YAML mapping; errors name `source` and the offending key."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: expected a mapping with keys 'vehicle', 'mode', 'gains'")
    for key in ("vehicle", "mode", "gains"):
        if key not in data:
            raise ValueError(f"{source}: missing key '{key}'")
    vehicle, mode, values = data["vehicle"], data["mode"], data["gains"]
    if mode not in MODES:
        raise ValueError(f"{source}: key 'mode' must be one of {MODES}, got {mode!r}")
    why = None if vehicle_name is None else vehicle_mismatch(vehicle, vehicle_name)
    if why:
        raise ValueError(
            f"{source}: key 'vehicle': the gains were {why} (gains are tuned per vehicle)"
        )
    if not isinstance(values, dict):
        raise ValueError(f"{source}: key 'gains' must be a mapping of gain names to numbers")
    pid_style = data.get("pid_style", "project")
    check_pid_style(pid_style, mode, source)
    for key in tuned_gain_names(mode, pid_style):
        if key not in values:
            raise ValueError(f"{source}: missing key 'gains.{key}'")
    unknown = set(values) - set(ALL_GAIN_NAMES)
    if unknown:
        raise ValueError(f"{source}: unknown key(s) {sorted('gains.' + k for k in unknown)}")
    for key, value in values.items():
        if not _is_number(value):
            raise ValueError(f"{source}: key 'gains.{key}' must be a finite number, got {value!r}")
        if value < 0:
            raise ValueError(f"{source}: key 'gains.{key}' must be non-negative, got {value}")
    metadata = data.get("metadata") or {}
    if not isinstance(metadata, dict):
        raise ValueError(f"{source}: key 'metadata' must be a mapping")
    ff_derivatives = data.get("ff_derivatives", "full")
    if ff_derivatives not in FF_DERIVATIVES:
        raise ValueError(
            f"{source}: key 'ff_derivatives' must be one of {FF_DERIVATIVES}, got "
            f"{ff_derivatives!r}"
        )
    return GainSet(
        **{k: float(v) for k, v in values.items()},
        mode=mode,
        vehicle=vehicle,
        ff_derivatives=ff_derivatives,
        pid_style=pid_style,
        name=str(data.get("name", Path(source).stem)),
        metadata=metadata,
    )


def source_gains_dir() -> Path:
    """config/gains of the source tree (next to this package)."""
    return Path(__file__).resolve().parent.parent / "config" / "gains"


def gains_dirs() -> list[Path]:
    """Where shipped gain sets are looked up: installed share dir (ament index), then source."""
    dirs = []
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            dirs.append(Path(get_package_share_directory("quad_gc")) / "config" / "gains")
        except (PackageNotFoundError, ValueError, LookupError, OSError):
            pass  # not installed, or no AMENT_PREFIX_PATH: source tree only
    except ImportError:
        pass
    dirs.append(source_gains_dir())
    return dirs


def find_gains(name: str, vehicle_name: str) -> Path:
    """Path of the shipped gain set NAME for a vehicle: <dir>/<vehicle>/<NAME>.yaml."""
    tried = []
    for d in gains_dirs():
        for candidate in (d / vehicle_name / f"{name}.yaml", d / f"{name}.yaml"):
            tried.append(str(candidate))
            if candidate.is_file():
                return candidate
    raise FileNotFoundError(
        f"no gain set named '{name}' for vehicle '{vehicle_name}'; looked in: {', '.join(tried)}"
    )


def list_gains(vehicle_name: str | None = None) -> list[str]:
    names = set()
    for d in gains_dirs():
        sub = d / vehicle_name if vehicle_name else d
        names |= {p.stem for p in sub.rglob("*.yaml")} if sub.is_dir() else set()
    return sorted(names)


def load_gains(name_or_path: str | Path, vehicle_name: str) -> GainSet:
    """Load a gain set by shipped NAME or from a YAML file, checked against the vehicle."""
    key = str(name_or_path)
    path = Path(key)
    if path.suffix.lower() not in (".yaml", ".yml"):
        path = find_gains(key, vehicle_name)
    elif not path.is_file():
        raise FileNotFoundError(f"gains file '{path}' does not exist")
    data = load_yaml_file(path, "gains file")
    return gains_from_dict(data, source=f"gains file '{path}'", vehicle_name=vehicle_name)
