"""Vehicle parameters (quad_sim.vehicles): the reference platform of SPEC.md, derived rotor
constants, YAML loading and validation."""

import dataclasses

import pytest

from quad_sim.vehicles import (
    AERIAL_MANIPULATOR,
    GRAVITY,
    QUADROTOR,
    VehicleParams,
    load_vehicle,
    vehicle_mismatch,
    vehicle_to_dict,
)


def test_reference_platform_values():
    for v in (QUADROTOR, AERIAL_MANIPULATOR):
        assert v.mass == 0.8
        assert v.inertia == (0.003063, 0.001720, 0.004585)
        assert v.thrust_to_weight == 3.0
        assert v.moment_limits == (0.5, 0.5, 0.025)
    assert QUADROTOR.ee_offset == (0.0, 0.0, 0.0) and not QUADROTOR.is_manipulator
    assert AERIAL_MANIPULATOR.ee_offset == (0.0, 0.16, 0.0) and AERIAL_MANIPULATOR.is_manipulator
    assert GRAVITY == 9.81


def test_rotor_constants_are_those_of_spec():
    v = QUADROTOR
    assert v.max_thrust == pytest.approx(3.0 * 0.8 * 9.81)
    assert v.rotor_max_thrust == pytest.approx(5.886)
    assert (v.arm_length, v.drag_ratio, v.motor_time_constant) == (0.12, 0.0162, 0.017)
    assert v.thrust_coefficient * v.max_rotor_speed**2 == pytest.approx(v.rotor_max_thrust)
    # The rotors can make more than the box limits (which clip the command first).
    assert v.arm_length * v.rotor_max_thrust > v.moment_limits[0]
    assert 2 * v.drag_ratio * v.rotor_max_thrust > 7 * v.moment_limits[2]


def test_builtin_names_load():
    assert load_vehicle("quadrotor") is QUADROTOR
    assert load_vehicle("aerial_manipulator") is AERIAL_MANIPULATOR


def test_yaml_overrides_a_base_vehicle(tmp_path):
    path = tmp_path / "heavy_arm.yaml"
    path.write_text(
        "base: aerial_manipulator\nmass: 1.2\ninertia: [0.004, 0.003, 0.006]\n"
        "ee_offset: [0.0, 0.2, -0.05]\nmotor_time_constant: 0.05\n"
    )
    v = load_vehicle(path)
    assert v.name == "heavy_arm"
    assert v.mass == 1.2
    assert v.inertia == (0.004, 0.003, 0.006)
    assert v.ee_offset == (0.0, 0.2, -0.05)
    assert v.motor_time_constant == 0.05
    assert v.moment_limits == AERIAL_MANIPULATOR.moment_limits  # inherited
    # vehicle_to_dict round-trips through YAML
    again = tmp_path / "again.yaml"
    import yaml

    again.write_text(yaml.safe_dump(vehicle_to_dict(v)))
    assert dataclasses.replace(load_vehicle(again), name=v.name) == v


def test_yaml_default_base_is_the_quadrotor(tmp_path):
    path = tmp_path / "light.yml"
    path.write_text("name: light\nmass: 0.5\n")
    v = load_vehicle(str(path))
    assert v.name == "light" and v.mass == 0.5 and v.ee_offset == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "text,message",
    [
        ("mass: 1.0\nwings: 2\n", "unknown field(s) ['wings']"),
        ("base: helicopter\n", "'base' must be one of"),
        ("- 1\n- 2\n", "expected a mapping"),
        ("mass: -1.0\n", "field 'mass'"),
    ],
)
def test_bad_yaml_files_raise_naming_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        load_vehicle(path)
    assert message in str(err.value)


def test_unknown_name_and_missing_file():
    with pytest.raises(ValueError, match="unknown vehicle 'hexacopter'"):
        load_vehicle("hexacopter")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_vehicle("/nonexistent/vehicle.yaml")


@pytest.mark.parametrize(
    "field,value",
    [
        ("mass", 0.0),
        ("mass", -0.8),
        ("mass", float("nan")),
        ("inertia", (0.003, 0.0, 0.004)),
        ("inertia", (0.003, -0.001, 0.004)),
        ("inertia", (0.001, 0.001, 0.004)),  # violates J_xx + J_yy >= J_zz
        ("inertia", (0.003, 0.002)),
        ("thrust_to_weight", 0.9),
        ("thrust_to_weight", -3.0),
        ("moment_limits", (0.5, -0.5, 0.025)),
        ("moment_limits", (0.5, 0.5, 0.0)),
        ("max_rotor_speed", -1000.0),
        ("arm_length", 0.0),
        ("drag_ratio", -0.01),
        ("mass", True),
        ("motor_time_constant", -0.001),
        ("ee_offset", (0.0, float("inf"), 0.0)),
    ],
)
def test_invalid_parameters_raise_naming_the_field(field, value):
    with pytest.raises(ValueError) as err:
        dataclasses.replace(QUADROTOR, **{field: value})
    assert f"field '{field}'" in str(err.value)
    assert "quadrotor" in str(err.value)


def test_vehicle_params_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        QUADROTOR.mass = 2.0
    assert isinstance(QUADROTOR, VehicleParams)


@pytest.mark.parametrize(
    "text,field",
    [
        ("inertia: [a, 0.002, 0.004]\n", "inertia"),
        ("inertia: 5\n", "inertia"),
        ("ee_offset: [0, 0.16]\n", "ee_offset"),
        ("moment_limits: null\n", "moment_limits"),
        ("mass: '0.8'\n", "mass"),
    ],
)
def test_malformed_yaml_values_name_the_field(tmp_path, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        load_vehicle(path)
    assert f"field '{field}'" in str(err.value)


def test_non_sequence_vector_field_raises_naming_the_field():
    with pytest.raises(ValueError, match="field 'inertia'"):
        dataclasses.replace(QUADROTOR, inertia=5.0)


def test_yaml_exponent_without_dot_is_a_number(tmp_path):
    # PyYAML (YAML 1.1) reads `1e-9` as the string '1e-9' (issue 11)
    f = tmp_path / "v.yaml"
    f.write_text("base: quadrotor\nmass: 8e-1\nmotor_time_constant: 17e-3\n")
    v = load_vehicle(f)
    assert v.mass == 0.8 and v.motor_time_constant == 0.017
    f.write_text("mass: 1e-9\ninertia: [3e-3, 2e-3, 4e-3]\n")
    assert load_vehicle(f).mass == 1e-9 and load_vehicle(f).inertia == (0.003, 0.002, 0.004)
    f.write_text("mass: '1e-9'\n")  # quoted: text, refused naming the field
    with pytest.raises(ValueError, match="field 'mass'"):
        load_vehicle(f)


# The one rule for 'may a controller made for vehicle A fly vehicle B' (gains and policies).
def test_recorded_parameters_must_agree_field_by_field_whatever_the_name():
    recorded = vehicle_to_dict(QUADROTOR)
    assert vehicle_mismatch(recorded, dataclasses.replace(QUADROTOR, name="my_copy")) is None
    heavier = dataclasses.replace(QUADROTOR, mass=QUADROTOR.mass * 1.01)
    why = vehicle_mismatch(recorded, heavier)
    assert "mass" in why and "inertia" not in why
    why = vehicle_mismatch(vehicle_to_dict(AERIAL_MANIPULATOR), QUADROTOR)
    assert "'aerial_manipulator', not 'quadrotor'" in why and "ee_offset" in why
    assert vehicle_mismatch({"name": "quadrotor"}, QUADROTOR).count("None vs") >= 1


def test_a_name_only_record_compares_names():
    assert vehicle_mismatch("quadrotor", QUADROTOR) is None
    assert vehicle_mismatch("quadrotor", "quadrotor") is None
    assert vehicle_mismatch("aerial_manipulator", "quadrotor") == (
        "made for vehicle 'aerial_manipulator', not 'quadrotor'"
    )
    assert vehicle_mismatch(vehicle_to_dict(QUADROTOR), "quadrotor") is None


def test_a_vehicle_file_with_a_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("base: quadrotor\nmass: [1.0\n")
    with pytest.raises(ValueError, match=rf"vehicle file '{path}': not valid YAML \(line 3"):
        load_vehicle(path)
