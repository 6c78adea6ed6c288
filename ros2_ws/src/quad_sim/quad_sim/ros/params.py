"""Typed ROS parameters, validated at start-up and on every later set, and the checks the
nodes share. A bad value is a StartupError: one line naming the parameter, exit code 2."""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.parameter import Parameter

from quad_sim.vehicles import load_vehicle

DTYPES = ("float64", "float32")


class StartupError(Exception):
    """A node cannot start (bad parameter, unknown vehicle, missing file): reported and exit 2."""


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Param:
    """One declared, typed ROS parameter. `check(value)` returns an error text or None."""

    name: str
    default: Any
    description: str
    check: Callable[[Any], str | None] | None = None
    read_only: bool = False


def vehicle_check(value) -> str | None:
    """Parameter check: a built-in vehicle name or a loadable vehicle YAML file."""
    try:
        load_vehicle(value)
    except (ValueError, FileNotFoundError) as exc:
        return str(exc)
    return None


def one_of(*choices) -> Callable[[Any], str | None]:
    return lambda v: None if v in choices else f"must be one of {list(choices)}, got {v!r}"


def positive(v) -> str | None:
    return (
        None
        if isinstance(v, (int, float)) and math.isfinite(v) and v > 0
        else f"must be a positive finite number, got {v!r}"
    )


def non_negative(v) -> str | None:
    return (
        None
        if isinstance(v, (int, float)) and math.isfinite(v) and v >= 0
        else f"must be a non-negative finite number, got {v!r}"
    )


def declare_parameters(
    node, params: Sequence[Param], cross_check: Callable[[dict], str | None] | None = None
) -> None:
    """Declare typed parameters (never auto-declared), validate their start-up values and every
    later set through a set-parameters callback. Raises StartupError on a bad start-up value or
    an override that names no declared parameter."""
    from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
    from rclpy.exceptions import InvalidParameterTypeException

    by_name = {p.name: p for p in params}
    for p in params:
        descriptor = ParameterDescriptor(
            description=p.description,
            read_only=p.read_only,
            type=Parameter.Type.from_parameter_value(p.default).value,
        )
        try:
            node.declare_parameter(p.name, p.default, descriptor)
        except InvalidParameterTypeException as exc:
            raise StartupError(
                f"parameter '{p.name}': wrong type ({exc}); expected "
                f"{type(p.default).__name__}, e.g. {p.default!r}"
            ) from None
    overrides = set(getattr(node, "_parameter_overrides", {}) or {})
    unknown = sorted(overrides - set(by_name) - {"use_sim_time", "start_type_description_service"})
    if unknown:
        raise StartupError(f"unknown parameter(s) {unknown}; declared: {sorted(by_name)}")
    values = {p.name: node.get_parameter(p.name).value for p in params}
    for p in params:
        if p.check is not None:
            why = p.check(values[p.name])
            if why:
                raise StartupError(f"invalid parameter '{p.name}': {why}")
    if cross_check is not None:
        why = cross_check(values)
        if why:
            raise StartupError(f"invalid parameters: {why}")

    def on_set(changes):
        new = {p.name: node.get_parameter(p.name).value for p in params}
        for change in changes:
            spec = by_name.get(change.name)
            if spec is None:
                continue
            if spec.check is not None:
                why = spec.check(change.value)
                if why:
                    return SetParametersResult(
                        successful=False, reason=f"parameter '{change.name}': {why}"
                    )
            new[change.name] = change.value
        if cross_check is not None:
            why = cross_check(new)
            if why:
                return SetParametersResult(successful=False, reason=why)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
