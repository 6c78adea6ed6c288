"""quad_sim.controller_factory: importing a factory, checking its parameters against its
signature, building a Controller, and the parameter files (YAML factory / params / metadata)."""

import textwrap

import pytest
import torch
import yaml

from quad_sim.control_interface import observe
from quad_sim.controller_factory import (
    FactoryError,
    build_factory_controller,
    check_params,
    import_factory,
    load_params_file,
    parse_source,
    resolve_source,
    write_params_file,
)
from quad_sim.state import make_state
from quad_sim.tasks import ReferenceWindow
from quad_sim.vehicles import GRAVITY, QUADROTOR

MODULE = '''
import torch

from pd_controller import PDController


class Scaled(PDController):
    """The test PD controller with its thrust times `scale`."""

    def __init__(self, vehicle, dtype, device, scale):
        super().__init__(vehicle, dtype)
        self.scale = scale
        self.device = device

    def act(self, obs):
        out = super().act(obs).clone()
        out[:, 0] *= self.scale
        return out


def make_scaled(vehicle, dtype, device="cpu", scale=1.0):
    return Scaled(vehicle, dtype, device, scale)


def make_required(vehicle, dtype, device="cpu", *, scale):
    return Scaled(vehicle, dtype, device, scale)


def make_any(vehicle, dtype, device="cpu", **params):
    return Scaled(vehicle, dtype, device, params.get("scale", 1.0))


def make_not_a_controller(vehicle, dtype, device="cpu"):
    return {"thrust": 1.0}


def make_broken(vehicle, dtype, device="cpu"):
    raise RuntimeError("no")
'''


@pytest.fixture
def factories(tmp_path, monkeypatch):
    (tmp_path / "code").mkdir()
    (tmp_path / "code" / "byoc_factories.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path / "code"))
    return "byoc_factories"


def hover_observation(n=3, dtype=torch.float64):
    """N vehicles at rest at the reference point (the origin, yaw 0, nothing moving)."""
    zeros = torch.zeros(n, 3, dtype=dtype)
    quat = torch.tensor([[0.0, 0.0, 0.0, 1.0]], dtype=dtype).expand(n, 4)
    state = make_state(zeros, zeros, quat, zeros)
    window = ReferenceWindow(torch.zeros(n, 11, 4, dtype=dtype), torch.zeros(n, 4, dtype=dtype))
    return observe(state, torch.zeros(3, dtype=dtype), window, torch.zeros(n, dtype=dtype))


def test_old_two_argument_factory_builds_the_test_pd_controller():
    ctl = build_factory_controller("pd_controller:make", QUADROTOR, torch.float64)
    wrench = ctl.act(hover_observation())
    assert wrench.shape == (3, 4)
    torch.testing.assert_close(
        wrench[:, 0], torch.full((3,), QUADROTOR.mass * GRAVITY, dtype=torch.float64)
    )
    torch.testing.assert_close(wrench[:, 1:], torch.zeros(3, 3, dtype=torch.float64))


def test_old_factory_refuses_another_device_and_any_parameter():
    with pytest.raises(FactoryError, match="takes no 'device' argument.*cuda"):
        build_factory_controller("pd_controller:make", QUADROTOR, torch.float64, device="cuda")
    with pytest.raises(FactoryError, match="does not accept parameter 'scale'"):
        build_factory_controller(
            "pd_controller:make", QUADROTOR, torch.float64, params={"scale": 2.0}
        )


def test_params_reach_the_factory(factories):
    ctl = build_factory_controller(
        f"{factories}:make_scaled", QUADROTOR, torch.float64, params={"scale": 2.0}
    )
    assert ctl.scale == 2.0 and ctl.device == "cpu"
    wrench = ctl.act(hover_observation())
    torch.testing.assert_close(
        wrench[:, 0], torch.full((3,), 2 * QUADROTOR.mass * GRAVITY, dtype=torch.float64)
    )
    ctl = build_factory_controller(
        f"{factories}:make_any", QUADROTOR, torch.float32, params={"scale": 0.5, "anything": 1}
    )
    assert ctl.scale == 0.5


@pytest.mark.parametrize(
    "spec, message",
    [
        ("no_colon", "expected 'MODULE:FUNCTION'"),
        ("a:b:c", "expected 'MODULE:FUNCTION'"),
        (":make", "expected 'MODULE:FUNCTION'"),
        ("no_such_module_xyz:make", "no module named 'no_such_module_xyz'"),
        ("pd_controller:no_such_function", "module 'pd_controller' has no 'no_such_function'"),
        ("pd_controller:GRAVITY", "'GRAVITY' is not callable"),
    ],
)
def test_bad_specs_get_one_clear_error(spec, message):
    with pytest.raises(FactoryError, match=message):
        import_factory(spec)


def test_check_params_names_the_parameter(factories):
    make = import_factory(f"{factories}:make_scaled")
    check_params(make, {"scale": 1.0})
    check_params(make, {})
    with pytest.raises(FactoryError, match="does not accept parameter 'kp'.*accepts: scale"):
        check_params(make, {"kp": 1.0})
    with pytest.raises(FactoryError, match="'device' is passed by the caller"):
        check_params(make, {"device": "cuda"})
    with pytest.raises(FactoryError, match="needs parameter 'scale'"):
        check_params(import_factory(f"{factories}:make_required"), {})


def test_a_factory_that_returns_no_controller_is_refused(factories):
    with pytest.raises(FactoryError, match="returned a dict, not a Controller"):
        build_factory_controller(f"{factories}:make_not_a_controller", QUADROTOR, torch.float64)
    with pytest.raises(RuntimeError, match="no"):  # the factory's own error is not masked
        build_factory_controller(f"{factories}:make_broken", QUADROTOR, torch.float64)


def test_params_file_round_trip(tmp_path, factories):
    path = tmp_path / "tuned.yaml"
    write_params_file(
        path,
        f"{factories}:make_scaled",
        {"scale": torch.tensor(1.25)},
        {"trials": 3, "val_reward": 9.5},
    )
    data = yaml.safe_load(path.read_text())
    assert data == {
        "factory": f"{factories}:make_scaled",
        "params": {"scale": 1.25},
        "metadata": {"trials": 3, "val_reward": 9.5},
    }
    assert load_params_file(path) == (
        f"{factories}:make_scaled",
        {"scale": 1.25},
        {"trials": 3, "val_reward": 9.5},
    )
    # no temporary file left beside it
    assert sorted(p.name for p in tmp_path.glob("*.yaml*")) == ["tuned.yaml"]
    spec, params, file = resolve_source(f"{path}")
    assert (spec, params, file) == (f"{factories}:make_scaled", {"scale": 1.25}, str(path))
    assert resolve_source(f"{factories}:make_scaled={path}")[1] == {"scale": 1.25}
    with pytest.raises(FactoryError, match="is for factory .*make_scaled', not 'pd_controller"):
        resolve_source(f"pd_controller:make={path}")


def test_writing_refuses_a_parameter_the_factory_does_not_take(tmp_path, factories):
    with pytest.raises(FactoryError, match="does not accept parameter 'kp'"):
        write_params_file(tmp_path / "x.yaml", f"{factories}:make_scaled", {"kp": 1.0}, {})
    assert not list(tmp_path.glob("*.yaml*"))


@pytest.mark.parametrize(
    "text, message",
    [
        ("- 1\n- 2\n", "expected a mapping"),
        ("factory: a:b\nparams: {}\ngains: {}\n", "unknown key 'gains'"),
        ("params: {x: 1}\n", "'factory' must be 'MODULE:FUNCTION'"),
        ("factory: a:b\nparams: [1, 2]\n", "'params' must be a mapping"),
        ("factory: a:b\nmetadata: 3\n", "'metadata' must be a mapping"),
        ("factory: a:b\nparams: {x: [1\n", "not valid YAML"),
    ],
)
def test_bad_params_files_name_the_file_and_the_key(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        load_params_file(path)
    assert str(path) in str(info.value)


def test_a_file_param_the_factory_does_not_take_names_the_file(tmp_path, factories):
    path = tmp_path / "wrong.yaml"
    path.write_text(
        textwrap.dedent(f"""\
        factory: {factories}:make_scaled
        params: {{scale: 1.0, kd: 2.0}}
    """)
    )
    with pytest.raises(FactoryError, match=f"'{path}'.*does not accept parameter 'kd'"):
        resolve_source(str(path))
    with pytest.raises(FileNotFoundError, match="missing.yaml' does not exist"):
        resolve_source(str(tmp_path / "missing.yaml"))


def test_parse_source_forms():
    assert parse_source("m:f") == ("m:f", None)
    assert parse_source("m:f=p.yaml") == ("m:f", "p.yaml")
    assert parse_source("dir/p.yml") == (None, "dir/p.yml")
    with pytest.raises(FactoryError, match="nothing after '='"):
        parse_source("m:f=")
