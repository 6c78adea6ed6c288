"""Gain sets: YAML round trip, shipped look-up, and bad files that fail naming file and key."""

import dataclasses

import pytest
import yaml

from quad_gc.gains import (
    GAIN_NAMES,
    GainSet,
    find_gains,
    list_gains,
    load_gains,
    save_gains,
    source_gains_dir,
)

VALUES = dict(
    kp_xy=16.0, kp_z=25.0, kv_xy=8.0, kv_z=10.0, kR_xy=400.0, kR_z=9.0, kw_xy=40.0, kw_z=6.0
)


def _write(tmp_path, data, name="g.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _good(**over):
    data = {
        "name": "X",
        "vehicle": "quadrotor",
        "mode": "ff",
        "gains": dict(VALUES),
        "metadata": {"task": "lissajous"},
    }
    data.update(over)
    return data


def test_round_trip_keeps_gains_mode_and_metadata(tmp_path):
    g = GainSet(
        **VALUES,
        ki_xy=1.0,
        ki_z=2.0,
        mode="pid",
        vehicle="quadrotor",
        name="T",
        metadata={"study": "s", "trial": 3, "objective": 12.5, "command": "x"},
    )
    back = load_gains(save_gains(g, tmp_path / "t.yaml", header="hello"), "quadrotor")
    assert back == g and back.metadata == g.metadata
    assert (tmp_path / "t.yaml").read_text().startswith("# hello")
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.kp_xy = 1.0


def test_every_shipped_set_loads_for_its_vehicle():
    for vehicle in ("quadrotor", "aerial_manipulator"):
        names = list_gains(vehicle)
        assert "GC-Man" in names
        for name in names:
            g = load_gains(name, vehicle)
            assert g.vehicle == vehicle and g.name == name
            for key in ("command", "commit", "date"):
                assert key in g.metadata, (name, key)
    # Found in the installed share dir (after colcon build, env.sh sourced) or else in the
    # source tree; either way it is the shipped file.
    found = find_gains("GC-Man", "quadrotor")
    assert found.read_bytes() == (source_gains_dir() / "quadrotor" / "GC-Man.yaml").read_bytes()


@pytest.mark.parametrize("key", GAIN_NAMES)
def test_missing_gain_fails_naming_file_and_key(tmp_path, key):
    data = _good()
    del data["gains"][key]
    path = _write(tmp_path, data)
    with pytest.raises(ValueError, match=rf"'{path}'.*missing key 'gains.{key}'"):
        load_gains(path, "quadrotor")


def test_pid_needs_integral_gains(tmp_path):
    path = _write(tmp_path, _good(mode="pid"))
    with pytest.raises(ValueError, match=r"missing key 'gains.ki_xy'"):
        load_gains(path, "quadrotor")


@pytest.mark.parametrize("key", ["vehicle", "mode", "gains"])
def test_missing_top_level_key_fails(tmp_path, key):
    data = _good()
    del data[key]
    path = _write(tmp_path, data)
    with pytest.raises(ValueError, match=rf"'{path}'.*missing key '{key}'"):
        load_gains(path, "quadrotor")


def test_negative_gain_fails_naming_file_and_key(tmp_path):
    data = _good()
    data["gains"]["kR_z"] = -1.0
    path = _write(tmp_path, data)
    with pytest.raises(ValueError, match=rf"'{path}'.*'gains.kR_z' must be non-negative"):
        load_gains(path, "quadrotor")


@pytest.mark.parametrize("value", ["fast", float("nan"), True, None])
def test_non_numeric_gain_fails(tmp_path, value):
    data = _good()
    data["gains"]["kv_z"] = value
    with pytest.raises(ValueError, match=r"'gains.kv_z' must be a finite number"):
        load_gains(_write(tmp_path, data), "quadrotor")


def test_wrong_vehicle_fails(tmp_path):
    path = _write(tmp_path, _good(vehicle="aerial_manipulator"))
    with pytest.raises(
        ValueError,
        match=rf"'{path}'.*key 'vehicle'.*for vehicle "
        r"'aerial_manipulator', not 'quadrotor'",
    ):
        load_gains(path, "quadrotor")


def test_unknown_mode_and_unknown_gain_fail(tmp_path):
    with pytest.raises(ValueError, match=r"key 'mode' must be one of"):
        load_gains(_write(tmp_path, _good(mode="mpc")), "quadrotor")
    data = _good()
    data["gains"]["kd_xy"] = 1.0
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['gains.kd_xy'\]"):
        load_gains(_write(tmp_path, data, "u.yaml"), "quadrotor")


def test_unknown_name_and_missing_file_fail_clearly(tmp_path):
    with pytest.raises(FileNotFoundError, match="no gain set named 'GC-Nope'.*looked in"):
        load_gains("GC-Nope", "quadrotor")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_gains(tmp_path / "none.yaml", "quadrotor")
    bad = tmp_path / "bad.yaml"
    bad.write_text("gains: [1, 2\n")
    with pytest.raises(ValueError, match=rf"'{bad}': not valid YAML"):
        load_gains(bad, "quadrotor")
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match=rf"'{bad}': expected a mapping"):
        load_gains(bad, "quadrotor")


def test_gainset_validates_on_construction():
    with pytest.raises(ValueError, match="gain 'kp_xy' must be non-negative"):
        GainSet(**{**VALUES, "kp_xy": -2.0})
    with pytest.raises(ValueError, match="'mode' must be one of"):
        GainSet(**VALUES, mode="lqr")


def test_ff_derivatives_option_round_trips_defaults_to_full_and_is_checked(tmp_path):
    assert load_gains(_write(tmp_path, _good()), "quadrotor").ff_derivatives == "full"
    ref = GainSet(**VALUES, ff_derivatives="reference", name="R")
    back = load_gains(save_gains(ref, tmp_path / "r.yaml"), "quadrotor")
    assert back.ff_derivatives == "reference" and back == ref
    with pytest.raises(ValueError, match=r"'.*b.yaml'.*key 'ff_derivatives' must be one of"):
        load_gains(_write(tmp_path, _good(ff_derivatives="jerk"), "b.yaml"), "quadrotor")
    with pytest.raises(ValueError, match="'ff_derivatives' must be one of"):
        GainSet(**VALUES, ff_derivatives="none")


def test_gains_read_numbers_as_the_vehicle_files_do(tmp_path):
    """`kp_xy: 2e1` is a number in a gains file as in a vehicle file (YAML 1.2), not text."""
    path = _write(tmp_path, _good())
    path.write_text(path.read_text().replace("kp_xy: 16.0", "kp_xy: 2e1"))
    assert load_gains(path, "quadrotor").kp_xy == 20.0


def test_a_gains_file_with_a_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: X\ngains: {kp_xy: 1\n")
    with pytest.raises(ValueError, match=rf"gains file '{path}': not valid YAML \(line 3"):
        load_gains(path, "quadrotor")


def test_pid_style_and_attitude_integral_gains_round_trip_default_to_project_and_are_checked(
    tmp_path,
):
    """Issue 22.2: pid_style (project | authors) and ki_R_xy, ki_R_z survive a save and load;
    a file without pid_style is the project's PID; bad values fail naming file and key."""
    old = _good(mode="pid", gains={**VALUES, "ki_xy": 1.0, "ki_z": 2.0})
    assert load_gains(_write(tmp_path, old), "quadrotor").pid_style == "project"
    g = GainSet(
        **VALUES,
        ki_xy=1.0,
        ki_z=2.0,
        ki_R_xy=300.0,
        ki_R_z=4.0,
        mode="pid",
        pid_style="authors",
        vehicle="quadrotor",
        name="A",
        metadata={"trial": 1},
    )
    path = save_gains(g, tmp_path / "a.yaml")
    saved = yaml.safe_load(path.read_text())
    assert saved["pid_style"] == "authors"
    assert saved["gains"]["ki_R_xy"] == 300.0 and saved["gains"]["ki_R_z"] == 4.0
    back = load_gains(path, "quadrotor")
    assert back == g and (back.ki_R_xy, back.ki_R_z, back.pid_style) == (300.0, 4.0, "authors")
    no_ki_r = _good(mode="pid", pid_style="authors", gains={**VALUES, "ki_xy": 1.0, "ki_z": 2.0})
    path = _write(tmp_path, no_ki_r, "m.yaml")
    with pytest.raises(ValueError, match=rf"'{path}'.*missing key 'gains.ki_R_xy'"):
        load_gains(path, "quadrotor")
    path = _write(tmp_path, {**old, "pid_style": "lee"}, "s.yaml")
    with pytest.raises(ValueError, match=rf"'{path}'.*key 'pid_style' must be one of"):
        load_gains(path, "quadrotor")
    path = _write(tmp_path, _good(pid_style="authors"), "f.yaml")
    with pytest.raises(ValueError, match=rf"'{path}'.*'pid_style' 'authors' needs mode 'pid'"):
        load_gains(path, "quadrotor")
    with pytest.raises(ValueError, match="gain 'ki_R_z' must be non-negative"):
        GainSet(**VALUES, mode="pid", pid_style="authors", ki_R_z=-1.0)
