"""Vehicle parameters: the reference quadrotor and the aerial manipulator (SPEC.md).

Every value is SI. The published values (mass, inertia, thrust-to-weight, moment limits,
end-effector offset) come from the authors' released code of the reference platform. The rotor
constants are not published; SPEC.md fixes physically typical values:

* per-rotor maximum thrust  f_max = T/W * m * g / 4   (5.886 N, derived)
* arm length                l = 0.12 m ("+" layout)
* drag/thrust ratio         c = k_m / k_t = 0.0162 m  (typical propeller torque-to-thrust ratio)
* motor time constant       tau_m = 0.017 s           (brushless motor + propeller)
* maximum rotor speed       Omega_max = 2500 rad/s (one choice; k_t = f_max / Omega_max^2
                                                    follows, and only k_t Omega^2 matters)

The rotors can then produce more than the published moment limits (l f_max = 0.71 N m roll/pitch,
2 c f_max = 0.19 N m yaw), so the limits are a box clip on the commanded wrench applied first in
both dynamics models (quad_sim.dynamics.clip_wrench). The former derivation of c from the yaw
limit (2.1 mm) made every yaw command saturate rotors under Realistic dynamics.
"""

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from quad_sim.yaml_files import load_yaml_file

GRAVITY = 9.81
"""Gravitational acceleration (m/s^2), along -z of the ENU world frame."""
TRACKED_POINTS = ("ee", "com")
"""Points a controller can track: the end-effector or the centre of mass."""


@dataclass(frozen=True)
class VehicleParams:
    """Constants of one vehicle (SI units; body frame FLU)."""

    name: str
    mass: float = 0.8
    """Total mass (kg)."""
    inertia: tuple[float, float, float] = (0.003063, 0.001720, 0.004585)
    """Principal moments of inertia about body x, y, z at the COM (kg m^2)."""
    thrust_to_weight: float = 3.0
    """Maximum collective thrust over weight (-)."""
    moment_limits: tuple[float, float, float] = (0.5, 0.5, 0.025)
    """Symmetric limits of the body moments about x, y, z (N m)."""
    arm_length: float = 0.12
    """Rotor distance from the COM, "+" layout (m); SPEC.md (not published for the platform)."""
    drag_ratio: float = 0.0162
    """k_m / k_t (m): rotor reaction torque per unit thrust; SPEC.md (not published)."""
    max_rotor_speed: float = 2500.0
    """Omega_max (rad/s), a choice: k_t follows from f_max, so it only scales Omega."""
    motor_time_constant: float = 0.017
    """tau_m of the first-order motor lag (s); SPEC.md (not published). 0: the limit of no lag
    (the rotors reach the commanded speeds within the physics step)."""
    ee_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """End-effector position from the COM in the body frame (m); zero for a plain quadrotor."""

    def __post_init__(self):
        def fail(field: str, why: str):
            raise ValueError(f"vehicle '{self.name}': field '{field}' {why}")

        for field in (
            "mass",
            "thrust_to_weight",
            "arm_length",
            "drag_ratio",
            "max_rotor_speed",
            "motor_time_constant",
        ):
            value = getattr(self, field)
            lowest = 0.0 if field == "motor_time_constant" else None  # 0: no motor lag
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and (value > 0 or value == lowest)
            ):
                fail(
                    field,
                    f"must be a {'non-negative' if lowest == 0 else 'positive'} finite "
                    f"number, got {value!r}",
                )
        for field in ("inertia", "moment_limits", "ee_offset"):
            value = getattr(self, field)
            try:
                ok = len(value) == 3 and all(math.isfinite(float(v)) for v in value)
            except (TypeError, ValueError):
                ok = False
            if not ok:
                fail(field, f"must be 3 finite numbers, got {value!r}")
        ixx, iyy, izz = self.inertia
        if min(self.inertia) <= 0:
            fail(
                "inertia",
                f"must be positive definite (all principal moments > 0), got {self.inertia}",
            )
        if ixx + iyy < izz or iyy + izz < ixx or izz + ixx < iyy:
            fail("inertia", f"violates the triangle inequality of a rigid body: {self.inertia}")
        if min(self.moment_limits) <= 0:
            fail("moment_limits", f"must be positive, got {self.moment_limits}")
        if self.thrust_to_weight <= 1:
            fail(
                "thrust_to_weight",
                f"must exceed 1 for the vehicle to hover, got {self.thrust_to_weight}",
            )

    @property
    def max_thrust(self) -> float:
        """Maximum collective thrust (N)."""
        return self.thrust_to_weight * self.mass * GRAVITY

    @property
    def rotor_max_thrust(self) -> float:
        """Maximum thrust of one rotor (N)."""
        return self.max_thrust / 4

    @property
    def thrust_coefficient(self) -> float:
        """k_t (N s^2 / rad^2): rotor thrust = k_t Omega^2."""
        return self.rotor_max_thrust / self.max_rotor_speed**2

    @property
    def is_manipulator(self) -> bool:
        return any(v != 0.0 for v in self.ee_offset)

    @property
    def default_point(self) -> str:
        """The point tracked unless a caller says otherwise: 'ee' (end-effector) for a
        manipulator, else 'com'. The one place this rule is written."""
        return "ee" if self.is_manipulator else "com"

    def tracked_point(self, point: str | None = None) -> str:
        """`point` ('ee' or 'com') checked, or default_point when None."""
        point = self.default_point if point is None else point
        if point not in TRACKED_POINTS:
            raise ValueError(f"point must be one of {TRACKED_POINTS}, got {point!r}")
        return point


QUADROTOR = VehicleParams(name="quadrotor")
AERIAL_MANIPULATOR = VehicleParams(name="aerial_manipulator", ee_offset=(0.0, 0.16, 0.0))
"""Reference quadrotor with a massless rigid arm; end-effector 0.16 m along body +y."""

BUILTIN_VEHICLES = {v.name: v for v in (QUADROTOR, AERIAL_MANIPULATOR)}


def load_vehicle(name_or_path: str | Path) -> VehicleParams:
    """A built-in vehicle by name, or one read from a YAML file of VehicleParams fields.

    A YAML file may give `base: quadrotor|aerial_manipulator` and override any field."""
    key = str(name_or_path)
    if key in BUILTIN_VEHICLES:
        return BUILTIN_VEHICLES[key]
    path = Path(key)
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise ValueError(
            f"unknown vehicle '{key}': use one of {sorted(BUILTIN_VEHICLES)} or a .yaml file"
        )
    if not path.is_file():
        raise FileNotFoundError(f"vehicle file '{path}' does not exist")
    data = load_yaml_file(path, "vehicle file") or {}
    if not isinstance(data, dict):
        raise ValueError(f"vehicle file '{path}': expected a mapping of fields")
    base = BUILTIN_VEHICLES.get(data.pop("base", "quadrotor"))
    if base is None:
        raise ValueError(f"vehicle file '{path}': 'base' must be one of {sorted(BUILTIN_VEHICLES)}")
    known = {f.name for f in dataclasses.fields(VehicleParams)}
    unknown = set(data) - known
    if unknown:
        raise ValueError(f"vehicle file '{path}': unknown field(s) {sorted(unknown)}")
    for field in ("inertia", "moment_limits", "ee_offset"):
        if field in data:
            try:
                data[field] = tuple(float(v) for v in data[field])
            except (TypeError, ValueError):
                raise ValueError(
                    f"vehicle file '{path}': field '{field}' must be 3 numbers, got {data[field]!r}"
                ) from None
    data.setdefault("name", path.stem)
    return dataclasses.replace(base, **data)


def vehicle_to_dict(vehicle: VehicleParams) -> dict:
    """Plain-data form of a vehicle (for metadata and YAML)."""
    return {
        k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(vehicle).items()
    }


PHYSICAL_FIELDS = ("mass", "inertia", "thrust_to_weight", "moment_limits", "ee_offset")
"""What must agree between the vehicle a controller was made for and the one it flies."""


def vehicle_mismatch(recorded, vehicle) -> str | None:
    """Why a controller made for `recorded` must not fly `vehicle`, or None when it may.

    recorded: the vehicle name, or vehicle_to_dict() of the vehicle (as policy files store it);
    vehicle: VehicleParams or a name. The one rule for gain sets and policies: with recorded
    parameters every PHYSICAL_FIELDS value must agree (relative 1e-6; the name may differ, a
    YAML copy of a vehicle is the same vehicle); with a name on either side, the names must."""
    name = vehicle if isinstance(vehicle, str) else vehicle.name
    if not isinstance(recorded, dict) or isinstance(vehicle, str):
        recorded_name = recorded.get("name") if isinstance(recorded, dict) else recorded
        if recorded_name == name:
            return None
        return f"made for vehicle '{recorded_name}', not '{name}'"
    here = vehicle_to_dict(vehicle)
    diff = []
    for field in PHYSICAL_FIELDS:
        a, b = recorded.get(field), here[field]
        a_list, b_list = (a if isinstance(a, list) else [a]), (b if isinstance(b, list) else [b])
        if (
            a is None
            or len(a_list) != len(b_list)
            or not all(
                math.isclose(float(x), float(y), rel_tol=1e-6, abs_tol=1e-9)
                for x, y in zip(a_list, b_list, strict=True)
            )
        ):
            diff.append(f"{field}: {a} vs {b}")
    if diff:
        return f"made for vehicle '{recorded.get('name')}', not '{name}': " + "; ".join(diff)
    return None
