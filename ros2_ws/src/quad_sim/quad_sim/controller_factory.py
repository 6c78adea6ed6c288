"""The one place a `factory:MODULE:FUNCTION` controller is built (offline rollouts, the tuner,
the benchmark's checks and the ROS controller node), and its parameter files.

A factory is a function

    FUNCTION(vehicle: VehicleParams, dtype: torch.dtype, device: str = "cpu", **params)
        -> Controller

(one that takes only (vehicle, dtype) still works: it builds on the cpu, without params).

A parameter file (YAML) carries a tuned controller:

    factory: examples.cascaded_pid:make_controller
    params:            # keyword arguments of the factory
      kp_xy: 2.5
    metadata:          # free-form provenance (tuner, commit, held-out metrics); optional
      commit: 1a2b3c4
"""

import importlib
import inspect
import math
from collections.abc import Callable
from pathlib import Path

import yaml

from quad_sim.atomic_file import atomic_write_text
from quad_sim.yaml_files import load_yaml_file

FILE_KEYS = ("factory", "params", "metadata")
RESERVED = ("vehicle", "dtype", "device")
"""Arguments the caller passes itself: never parameters of a file."""


class FactoryError(ValueError):
    """A factory spec, its parameters or a parameter file that cannot be used (one line)."""


def import_factory(spec: str) -> Callable:
    """The function SPEC names: 'MODULE:FUNCTION' (examples.cascaded_pid:make_controller)."""
    module_name, sep, func_name = str(spec).partition(":")
    if not sep or not module_name or not func_name or ":" in func_name:
        raise FactoryError(
            f"factory '{spec}': expected 'MODULE:FUNCTION' (e.g. "
            "'examples.cascaded_pid:make_controller')"
        )
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and module_name.startswith(exc.name):
            raise FactoryError(
                f"factory '{spec}': no module named '{exc.name}' on the Python path"
            ) from None
        raise FactoryError(f"factory '{spec}': importing '{module_name}' failed: {exc}") from None
    except Exception as exc:  # an error inside the user's module, reported in one line
        raise FactoryError(
            f"factory '{spec}': importing '{module_name}' failed: {type(exc).__name__}: {exc}"
        ) from None
    func = getattr(module, func_name, None)
    if func is None:
        raise FactoryError(f"factory '{spec}': module '{module_name}' has no '{func_name}'")
    if not callable(func):
        raise FactoryError(f"factory '{spec}': '{func_name}' is not callable")
    return func


def _signature(factory: Callable) -> inspect.Signature:
    try:
        return inspect.signature(factory)
    except (TypeError, ValueError) as exc:
        raise FactoryError(f"factory {_name(factory)}: cannot read its signature ({exc})") from None


def _name(factory: Callable) -> str:
    return f"{getattr(factory, '__module__', '?')}:{getattr(factory, '__qualname__', factory)}"


def accepts_device(factory: Callable) -> bool:
    """Whether FACTORY takes a `device` argument (or **kwargs)."""
    params = _signature(factory).parameters
    return "device" in params or any(p.kind == p.VAR_KEYWORD for p in params.values())


def check_params(factory: Callable, params: dict) -> None:
    """FactoryError naming a parameter FACTORY does not accept (from its signature), a
    reserved name (vehicle, dtype, device) or a required parameter PARAMS lacks."""
    if not isinstance(params, dict):
        raise FactoryError(
            f"factory {_name(factory)}: params must be a mapping, got {type(params).__name__}"
        )
    for name in params:
        if name in RESERVED:
            raise FactoryError(
                f"factory {_name(factory)}: '{name}' is passed by the caller, not a parameter"
            )
    sig = list(_signature(factory).parameters.values())
    positional = [p for p in sig if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    own = [
        p
        for p in sig
        if p not in positional[:2]
        and p.name != "device"
        and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]
    if not any(p.kind == p.VAR_KEYWORD for p in sig):
        known = {p.name for p in own if p.kind != p.POSITIONAL_ONLY}
        for name in params:
            if name not in known:
                raise FactoryError(
                    f"factory {_name(factory)} does not accept parameter "
                    f"'{name}' (it accepts: {', '.join(sorted(known)) or 'none'})"
                )
    for p in own:
        if p.default is p.empty and p.name not in params:
            raise FactoryError(f"factory {_name(factory)} needs parameter '{p.name}'")


def is_controller(obj) -> bool:
    """Whether OBJ implements quad_sim.control_interface.Controller (callable reset and act)."""
    return callable(getattr(obj, "reset", None)) and callable(getattr(obj, "act", None))


def build_factory_controller(
    spec: str, vehicle, dtype, device: str = "cpu", params: dict | None = None
):
    """The Controller FUNCTION(vehicle, dtype, device=device, **params) of SPEC."""
    factory = import_factory(spec)
    params = dict(params or {})
    check_params(factory, params)
    if accepts_device(factory):
        controller = factory(vehicle, dtype, device=device, **params)
    elif str(device) == "cpu":
        controller = factory(vehicle, dtype, **params)
    else:
        raise FactoryError(
            f"factory '{spec}' takes no 'device' argument: it builds on the cpu "
            f"only, asked for {device}"
        )
    if not is_controller(controller):
        raise FactoryError(
            f"factory '{spec}' returned a {type(controller).__name__}, not a "
            "Controller (reset(mask) and act(observation))"
        )
    return controller


def _plain(value, where: str):
    """VALUE as YAML-safe plain data (numpy / torch scalars as Python numbers)."""
    if isinstance(value, dict):
        return {str(k): _plain(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise FactoryError(f"{where}: not a finite number ({value})")
        return value
    item = getattr(value, "item", None)
    if callable(item):
        return _plain(item(), where)
    raise FactoryError(f"{where}: cannot be written to YAML ({type(value).__name__})")


def write_params_file(
    path: str | Path, factory_spec: str, params: dict, metadata: dict | None = None
) -> Path:
    """Write a parameter file (whole or not at all); the spec is checked to be importable and
    PARAMS to be accepted by it first."""
    check_params(import_factory(factory_spec), dict(params))
    data = {
        "factory": str(factory_spec),
        "params": _plain(dict(params), "params"),
        "metadata": _plain(dict(metadata or {}), "metadata"),
    }
    return atomic_write_text(path, yaml.safe_dump(data, sort_keys=False))


def load_params_file(path: str | Path) -> tuple[str, dict, dict]:
    """(factory spec, params, metadata) of a parameter file; errors name the file and the key."""
    path = Path(path)
    where = f"controller parameter file '{path}'"
    if not path.is_file():
        raise FileNotFoundError(f"{where} does not exist")
    data = load_yaml_file(path, "controller parameter file")
    if not isinstance(data, dict):
        raise FactoryError(f"{where}: expected a mapping with keys {', '.join(FILE_KEYS)}")
    unknown = [k for k in data if k not in FILE_KEYS]
    if unknown:
        raise FactoryError(f"{where}: unknown key '{unknown[0]}' (keys: {', '.join(FILE_KEYS)})")
    spec = data.get("factory")
    if not isinstance(spec, str) or ":" not in spec:
        raise FactoryError(f"{where}: 'factory' must be 'MODULE:FUNCTION', got {spec!r}")
    params = data.get("params") or {}
    metadata = data.get("metadata") or {}
    for key, value in (("params", params), ("metadata", metadata)):
        if not isinstance(value, dict):
            raise FactoryError(f"{where}: '{key}' must be a mapping, got {value!r}")
    for name in params:
        if not isinstance(name, str):
            raise FactoryError(f"{where}: params: parameter name {name!r} is not text")
    return spec, params, metadata


def parse_source(text: str) -> tuple[str | None, str | None]:
    """(factory spec, parameter file) of a command-line source: 'MODULE:FUNCTION',
    'MODULE:FUNCTION=PARAMS.yaml' or 'PARAMS.yaml' (the file names its factory)."""
    text = str(text).strip()
    spec, sep, file = text.partition("=")
    if sep:
        if not file:
            raise FactoryError(
                f"factory '{text}': nothing after '=' (expected MODULE:FUNCTION=PARAMS.yaml)"
            )
        return spec, file
    if text.endswith((".yaml", ".yml")):
        return None, text
    return text, None


def resolve_source(text: str) -> tuple[str, dict, str | None]:
    """(factory spec, params, parameter file or None) of a command-line source (parse_source)."""
    return resolve(*parse_source(text))


def resolve(spec: str | None, file: str | None) -> tuple[str, dict, str | None]:
    """(factory spec, params, FILE): FILE's params (none without a file), checked against the
    factory; a file naming another factory than SPEC is refused."""
    if not file:
        import_factory(spec)
        return spec, {}, None
    file_spec, params, _ = load_params_file(file)
    if spec and spec != file_spec:
        raise FactoryError(
            f"controller parameter file '{file}' is for factory '{file_spec}', not '{spec}'"
        )
    try:
        check_params(import_factory(file_spec), params)
    except FactoryError as exc:
        raise FactoryError(f"controller parameter file '{file}': {exc}") from None
    return file_spec, params, file
