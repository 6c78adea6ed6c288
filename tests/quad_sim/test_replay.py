"""Open-loop replay (quad_sim.replay) and the `simulate` CLI (quad_sim.simulate_cli)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from quad_sim.replay import (
    STATE_COLUMNS,
    Commands,
    ReplayError,
    check_time_unit,
    parse_commands,
    parse_initial_state,
    read_commands,
    read_initial_state,
    read_states,
    replay,
    write_states,
)
from quad_sim.simulate_cli import main
from quad_sim.vehicles import AERIAL_MANIPULATOR, GRAVITY, QUADROTOR

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "ros2_ws" / "src" / "quad_sim" / "config" / "examples"
LEVEL = {
    "position": [0.0, 0.0, 1.0],
    "quaternion": [0.0, 0.0, 0.0, 1.0],
    "velocity": [0.0, 0.0, 0.0],
    "angular_velocity": [0.0, 0.0, 0.0],
}


def write_inputs(tmp_path, state=None, commands="t,thrust,mx,my,mz\n0,7.848,0,0,0\n"):
    s, c = tmp_path / "state.json", tmp_path / "cmds.csv"
    s.write_text(json.dumps(LEVEL if state is None else state))
    c.write_text(commands)
    return s, c


def simulate_argv(initial, commands, out, vehicle="quadrotor", dynamics="simple", *extra):
    """The `simulate` command line replaying COMMANDS from INITIAL into OUT."""
    return [
        "--vehicle",
        str(vehicle),
        "--dynamics",
        dynamics,
        "--initial",
        str(initial),
        "--commands",
        str(commands),
        "--out",
        str(out),
        *extra,
    ]


# --------------------------------------------------------------------------- physics via the CLI
@pytest.mark.parametrize("dynamics", ["simple", "realistic"])
def test_constant_thrust_free_flight_matches_the_analytic_parabola(tmp_path, dynamics):
    """Tilted by 0.3 rad about x, no rotation, constant thrust 10 N: the acceleration
    R e3 f / m - g e3 is constant, so p(t) = p0 + v0 t + a t^2 / 2 (1 s, tol 1e-9 m).
    Realistic: the rotors start at the steady-state speeds of the first command."""
    roll = 0.3
    state = {
        "position": [1.0, 2.0, 3.0],
        "quaternion": [math.sin(roll / 2), 0, 0, math.cos(roll / 2)],
        "velocity": [1.0, -2.0, 0.5],
        "angular_velocity": [0.0, 0.0, 0.0],
    }
    rows = "".join(f"{k * 0.02:.2f},10,0,0,0\n" for k in range(50))
    s, c = write_inputs(tmp_path, state, "t,thrust,mx,my,mz\n" + rows)
    out = tmp_path / "states.csv"
    assert main(simulate_argv(s, c, out, "quadrotor", dynamics)) == 0
    header, table = read_states(out)
    assert header == STATE_COLUMNS
    assert table.shape == (101, 14)  # t = 0, 0.01, ..., 1.00
    t = table[:, 0]
    assert np.allclose(t, np.arange(101) * 0.01, atol=1e-12, rtol=0)
    acc = np.array([0.0, -math.sin(roll), math.cos(roll)]) * 10.0 / 0.8 - np.array([0, 0, GRAVITY])
    p0, v0 = np.array(state["position"]), np.array(state["velocity"])
    expected = p0 + v0 * t[:, None] + 0.5 * acc * t[:, None] ** 2
    assert np.abs(table[:, 1:4] - expected).max() < 1e-9
    assert np.abs(table[:, 8:11] - (v0 + acc * t[:, None])).max() < 1e-9
    assert np.abs(table[:, 4:8] - np.array(state["quaternion"])).max() < 1e-12
    assert np.abs(table[:, 11:14]).max() < 1e-12


def test_each_row_is_held_until_the_next_rows_t():
    """Free fall for 0.5 s, then 2 m g for 0.5 s: v_z(1) = -g 0.5 + g 0.5 = 0 and
    z(1) = z0 - g 0.25 / 2 - g 0.25 / 2 + g 0.25 = z0 - g / 4 exactly (piecewise parabola)."""
    commands = parse_commands("t,thrust,mx,my,mz\n0,0,0,0,0\n0.5,15.696,0,0,0\n")
    result = replay(QUADROTOR, "simple", parse_initial_state(LEVEL), commands, duration=1.0)
    assert result.t.shape == (101,)
    final = result.states[-1]
    assert final[9] == pytest.approx(0.0, abs=1e-12)
    assert final[2] == pytest.approx(1.0 - GRAVITY / 4, abs=1e-12)
    assert result.states[50, 9] == pytest.approx(-GRAVITY * 0.5, abs=1e-12)


@pytest.mark.parametrize(
    "text,duration,last_t",
    [
        ("t,thrust,mx,my,mz\n0,0,0,0,0\n0.02,0,0,0,0\n0.04,0,0,0,0\n", None, 0.06),  # held 0.02 s
        ("t,thrust,mx,my,mz\n0,0,0,0,0\n", None, 0.01),  # a single row: one physics step
        ("t,thrust,mx,my,mz\n0,0,0,0,0\n0.5,0,0,0,0\n", None, 1.0),
        ("t,thrust,mx,my,mz\n0,0,0,0,0\n0.02,0,0,0,0\n", 0.3, 0.3),  # the last row held to the end
        ("t,thrust,mx,my,mz\n0,0,0,0,0\n0.5,0,0,0,0\n", 0.2, 0.2),  # truncated
        ("t,thrust,mx,my,mz\n1.5,0,0,0,0\n1.52,0,0,0,0\n", None, 1.54),  # starts at the first t
    ],
)
def test_duration_and_output_rows(text, duration, last_t):
    result = replay(
        QUADROTOR, "simple", parse_initial_state(LEVEL), parse_commands(text), duration=duration
    )
    assert result.t[-1] == pytest.approx(last_t)
    assert len(result.t) == round((last_t - result.t[0]) / 0.01) + 1
    assert np.allclose(np.diff(result.t), 0.01)


def test_round_trip_through_the_files(tmp_path):
    """STATE.json -> replay -> STATES.csv -> read back: bit-identical float64 values, and the
    first row is the initial state."""
    state = {
        "position": [0.1, -0.2, 1.5],
        "quaternion": [0.1, 0.2, 0.3, math.sqrt(1 - 0.14)],
        "velocity": [0.3, 0.2, -0.1],
        "angular_velocity": [0.5, -0.4, 0.3],
    }
    s, c = write_inputs(
        tmp_path, state, "mz,my,mx,thrust,t\n0.001,0.002,-0.003,9.0,0\n0,0,0.01,7,0.1\n"
    )
    commands = read_commands(c)
    assert commands.t.tolist() == [0.0, 0.1]  # columns given in another order
    assert commands.wrench.tolist() == [[9.0, -0.003, 0.002, 0.001], [7.0, 0.01, 0.0, 0.0]]
    result = replay(AERIAL_MANIPULATOR, "realistic", read_initial_state(s), commands)
    out = tmp_path / "states.csv"
    write_states(out, result)
    header, table = read_states(out)
    assert header == STATE_COLUMNS
    assert np.array_equal(table[:, 1:], result.states)
    assert np.array_equal(table[:, 0], np.round(result.t, 9))
    assert table[0, 1:].tolist() == pytest.approx(
        state["position"] + state["quaternion"] + state["velocity"] + state["angular_velocity"],
        abs=1e-15,
    )
    assert len(table) == 21


def test_float32_replay_is_close_to_float64(tmp_path):
    s, c = EXAMPLES / "state.json", EXAMPLES / "commands.csv"
    out32, out64 = tmp_path / "s32.csv", tmp_path / "s64.csv"
    for dtype, out in (("float32", out32), ("float64", out64)):
        assert main(simulate_argv(s, c, out, "quadrotor", "realistic", "--dtype", dtype)) == 0
    (_, a), (_, b) = read_states(out32), read_states(out64)
    assert a.shape == b.shape == (201, 14)
    assert np.abs(a - b).max() < 1e-4


def test_end_effector_columns(tmp_path):
    s, c = write_inputs(tmp_path, commands="t,thrust,mx,my,mz\n0,7.848,0.001,0,0.0005\n")
    out = tmp_path / "states.csv"
    argv = simulate_argv(s, c, out, "aerial_manipulator", "simple", "--duration", "0.5", "--ee")
    assert main(argv) == 0
    header, table = read_states(out)
    assert header[-6:] == ("ex", "ey", "ez", "evx", "evy", "evz")
    arm = np.linalg.norm(table[:, 14:17] - table[:, 1:4], axis=1)
    assert np.allclose(arm, 0.16)
    assert table[0, 14:17].tolist() == pytest.approx([0.0, 0.16, 1.0])


def test_example_files_replay(tmp_path, capsys):
    out = tmp_path / "states.csv"
    assert main(simulate_argv(EXAMPLES / "state.json", EXAMPLES / "commands.csv", out)) == 0
    assert "201 states" in capsys.readouterr().out
    _, table = read_states(out)
    assert table[-1, 3] > 1.3  # the example climbs from 1 m


# --------------------------------------------------------------------------- malformed inputs
@pytest.mark.parametrize(
    "text,message",
    [
        ("t,thrust,mx,my\n0,1,0,0\n", "row 1: missing column 'mz'"),
        ("t,thrust,mx,my,mz,fz\n0,1,0,0,0,0\n", "row 1, column 6: unexpected column 'fz'"),
        ("t,thrust,mx,my,mz,mx\n0,1,0,0,0,0\n", "column 'mx' appears twice"),
        (
            "t,thrust,mx,my,mz\n0,1,0,0,0\n0.02,1,0,0,0\n0.02,1,0,0,0\n",
            "row 4, column 't': times must increase strictly",
        ),
        (
            "t,thrust,mx,my,mz\n0,1,0,0,0\n0.04,1,0,0,0\n0.02,1,0,0,0\n",
            "row 4, column 't': times must increase strictly (0.02 s after 0.04 s)",
        ),
        ("t,thrust,mx,my,mz\n0,1,0,0,0\n0.02,1,nan,0,0\n", "row 3, column 'mx': not finite: 'nan'"),
        ("t,thrust,mx,my,mz\n0,1,0,0,0\n0.02,inf,0,0,0\n", "row 3, column 'thrust': not finite"),
        ("t,thrust,mx,my,mz\n0,1,0,0,abc\n", "row 2, column 'mz': not a number: 'abc'"),
        ("t,thrust,mx,my,mz\n0,1,0,0,\n", "row 2, column 'mz': not a number: ''"),
        ("t,thrust,mx,my,mz\n0,1,0,0\n", "row 2: expected 5 values (t,thrust,mx,my,mz), got 4"),
        ("t,thrust,mx,my,mz\n\n0,1,0,0,0\n\n0.02,1,0,x,0\n", "row 5, column 'my'"),  # blank lines
        ("", "empty file"),
        ("t,thrust,mx,my,mz\n", "no command rows"),
    ],
)
def test_malformed_commands_name_file_row_and_column(tmp_path, text, message):
    path = tmp_path / "cmds.csv"
    path.write_text(text)
    with pytest.raises(ReplayError) as err:
        read_commands(path)
    assert str(err.value).startswith(f"{path}: ")
    assert message in str(err.value)


def test_command_times_off_the_physics_grid_are_rejected():
    commands = parse_commands(
        "t,thrust,mx,my,mz\n0,1,0,0,0\n0.02,1,0,0,0\n0.025,1,0,0,0\n", "c.csv"
    )
    with pytest.raises(ReplayError, match=r"c.csv: row 4, column 't': 0.025 s is not on the 100"):
        replay(QUADROTOR, "simple", parse_initial_state(LEVEL), commands, source="c.csv")
    with pytest.raises(ReplayError, match="duration 0.015 s is not a whole number"):
        replay(
            QUADROTOR,
            "simple",
            parse_initial_state(LEVEL),
            Commands(np.array([0.0]), np.zeros((1, 4))),
            duration=0.015,
        )


@pytest.mark.parametrize(
    "change,message",
    [
        ({"quaternion": [0.0, 0.0, 0.0, 0.5]}, "key 'quaternion': not a unit quaternion"),
        ({"quaternion": [0.0, 0.0, 0.0, 0.0]}, "not a unit quaternion (x, y, z, w): norm 0"),
        ({"quaternion": [0.0, 0.0, 1.0]}, "key 'quaternion': expected a list of 4 numbers"),
        ({"velocity": [0.0, float("nan"), 0.0]}, "key 'velocity'[1]: not finite"),
        ({"position": [0.0, "1", 0.0]}, "key 'position'[1]: not a number: '1'"),
        ({"angular_velocity": None}, "key 'angular_velocity': expected a list of 3 numbers"),
        ({"omega": [0, 0, 0]}, "unknown key(s) ['omega']"),
        ({"rotor_speed": [500, 500, -1, 500]}, "rotor speeds must be >= 0"),
    ],
)
def test_malformed_initial_state_names_the_key(tmp_path, change, message):
    state = dict(LEVEL) | change
    path = tmp_path / "state.json"
    path.write_text(json.dumps(state))
    with pytest.raises(ReplayError) as err:
        read_initial_state(path)
    assert str(err.value).startswith(f"{path}: ")
    assert message in str(err.value)


def test_initial_state_missing_key_invalid_json_and_nearly_unit_quaternion(tmp_path):
    path = tmp_path / "state.json"
    path.write_text(json.dumps({k: v for k, v in LEVEL.items() if k != "velocity"}))
    with pytest.raises(ReplayError, match="missing key 'velocity'"):
        read_initial_state(path)
    path.write_text('{"position": [0, 0, 1],\n "quaternion": [0, 0, 0, 1]\n "velocity"')
    with pytest.raises(ReplayError, match="invalid JSON at line 3 column 2"):
        read_initial_state(path)
    # four decimals are accepted and renormalised
    state = parse_initial_state(LEVEL | {"quaternion": [0, 0, 0.7071, 0.7071]})
    assert math.isclose(math.hypot(*state.quaternion), 1.0, rel_tol=1e-15)


def test_initial_rotor_speed(tmp_path):
    commands = parse_commands("t,thrust,mx,my,mz\n0,7.848,0,0,0\n")
    stopped = parse_initial_state(LEVEL | {"rotor_speed": [0, 0, 0, 0]})
    falling = replay(QUADROTOR, "realistic", stopped, commands, duration=0.1)
    hovering = replay(QUADROTOR, "realistic", parse_initial_state(LEVEL), commands, duration=0.1)
    assert falling.states[-1, 9] < -0.2  # spin-up from zero: it sinks
    assert abs(hovering.states[-1, 9]) < 1e-12  # steady-state rotors hold the hover
    too_fast = parse_initial_state(LEVEL | {"rotor_speed": [3000, 0, 0, 0]})
    with pytest.raises(ReplayError, match="rotor_speed above Omega_max"):
        replay(QUADROTOR, "realistic", too_fast, commands)


def test_a_diverging_replay_is_an_error():
    commands = Commands(np.array([0.0]), np.array([[1e300, 0.0, 0.0, 0.0]]))
    state = parse_initial_state(LEVEL | {"velocity": [1e308, 0, 0]})
    with pytest.raises(ReplayError, match="became non-finite at t = 0.01 s"):
        replay(QUADROTOR, "simple", state, commands, dtype=torch.float64)


# --------------------------------------------------------------------------- CLI errors
@pytest.mark.parametrize(
    "args,message",
    [
        (["--vehicle", "hexacopter"], "unknown vehicle 'hexacopter'"),
        (["--vehicle", "missing.yaml"], "vehicle file 'missing.yaml' does not exist"),
        (["--commands", "missing.csv"], "commands file 'missing.csv' does not exist"),
        (["--initial", "missing.json"], "initial state file 'missing.json' does not exist"),
        (["--out", "/nonexistent/dir/states.csv"], "cannot access '/nonexistent/dir/states.csv'"),
        (["--duration", "-1"], "duration must be positive"),
    ],
)
def test_cli_errors_are_one_line_with_exit_status_2(tmp_path, capsys, args, message):
    s, c = write_inputs(tmp_path)
    argv = {
        "--vehicle": "quadrotor",
        "--dynamics": "simple",
        "--initial": str(s),
        "--commands": str(c),
        "--out": str(tmp_path / "out.csv"),
    }
    argv.update(dict(zip(args[::2], args[1::2], strict=True)))
    assert main([x for kv in argv.items() for x in kv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("simulate: error: ")
    assert message in err


def test_cli_usage_errors_exit_2_with_one_line(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--dynamics", "simple"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "required: --vehicle" in err
    with pytest.raises(SystemExit) as exit_info:
        main(simulate_argv("a", "b", "c", "quadrotor", "fancy"))
    assert exit_info.value.code == 2
    assert "invalid choice: 'fancy'" in capsys.readouterr().err


def test_cli_as_a_process_reports_malformed_input_without_traceback(tmp_path):
    s, c = write_inputs(tmp_path, commands="t,thrust,mx,my,mz\n0,1,0,0,0\n0.02,1,0,nan,0\n")
    proc = subprocess.run(
        [sys.executable, "-m", "quad_sim.simulate_cli", *simulate_argv(s, c, tmp_path / "o.csv")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr == f"simulate: error: {c}: row 3, column 'my': not finite: 'nan'\n"
    assert not (tmp_path / "o.csv").exists()


def test_vehicle_from_a_yaml_file(tmp_path):
    """A 1.6 kg vehicle under the 0.8 kg hover thrust sinks at g / 2."""
    vehicle = tmp_path / "heavy.yaml"
    vehicle.write_text("mass: 1.6\n")
    s, c = write_inputs(tmp_path)
    out = tmp_path / "states.csv"
    assert main(simulate_argv(s, c, out, vehicle, "simple", "--duration", "1")) == 0
    _, table = read_states(out)
    assert table[-1, 10] == pytest.approx(7.848 / 1.6 - GRAVITY, abs=1e-12)


# --------------------------------------------------------------------------- issue 11
def _ms_files(tmp_path, bom=False):
    rows = "".join(f"{20 * k},{0.8 * GRAVITY},0,0,0\n" for k in range(150))  # 3 s in ms
    cmds = tmp_path / "cmds.csv"
    cmds.write_bytes(("\ufeff" if bom else "").encode() + ("t,thrust,mx,my,mz\n" + rows).encode())
    state = tmp_path / "state.json"
    state.write_bytes(("\ufeff" if bom else "").encode() + (EXAMPLES / "state.json").read_bytes())
    return simulate_argv(state, cmds, tmp_path / "out.csv")


def test_milliseconds_are_refused_in_one_line_and_converted_on_request(tmp_path, capsys):
    argv = _ms_files(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "looks like milliseconds" in err and "--time-unit" in err
    assert not (tmp_path / "out.csv").exists()
    assert main(argv + ["--time-unit", "ms"]) == 0
    assert "301 states, t = 0 .. 3 s" in capsys.readouterr().out


def test_utf8_bom_is_not_part_of_the_first_column(tmp_path, capsys):
    assert main(_ms_files(tmp_path, bom=True) + ["--time-unit", "ms"]) == 0
    assert "301 states" in capsys.readouterr().out


def test_a_long_replay_nobody_asked_for_is_refused(tmp_path, capsys):
    """Issue 26: non-whole large times (100000.5 s) silently replayed 10^7 steps."""
    argv = _ms_files(tmp_path)
    cmds = tmp_path / "cmds.csv"
    cmds.write_text(f"t,thrust,mx,my,mz\n0,{0.8 * GRAVITY},0,0,0\n100000.5,0,0,0,0\n")
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "spans 100000.5 s" in err and "--time-unit s" in err
    assert not (tmp_path / "out.csv").exists()
    commands = read_commands(cmds)
    check_time_unit(commands, duration=1.0)  # a duration asks for what it gets
    with pytest.raises(ReplayError, match="20,000,100-step replay"):  # the last row held as long
        check_time_unit(commands)
