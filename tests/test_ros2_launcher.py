"""The minimal `ros2` launcher (tools/ros2/ros2) against a fake ament prefix in tmp_path."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

LAUNCHER = Path(__file__).resolve().parents[1] / "tools" / "ros2" / "ros2"


def _write_exe(path, body):
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(0o755)


@pytest.fixture
def prefix(tmp_path):
    """An ament prefix holding package fake_pkg with two executables and one data file."""
    root = tmp_path / "prefix"
    index = root / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    (index / "fake_pkg").touch()
    lib = root / "lib" / "fake_pkg"
    lib.mkdir(parents=True)
    _write_exe(lib / "echo_args", 'printf "%s\\n" "$@"\necho "FOO=$FOO"\nexit 3\n')
    _write_exe(
        lib / "wait_term",
        "trap 'echo got-term; exit 7' TERM\necho ready\nwhile :; do sleep 0.05; done\n",
    )
    (lib / "data.txt").write_text("not executable\n")
    return root


def _env(prefix):
    # Copy of the current environment (LD_LIBRARY_PATH and _ROS_WHEELS_BOOTSTRAP_COMPLETE
    # travel together) with only the fake prefix in the ament index.
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix))
    env.pop("FOO", None)
    return env


def ros2(prefix, *args):
    return subprocess.run(
        [sys.executable, str(LAUNCHER), *args],
        env=_env(prefix),
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_launcher_is_an_executable_python_script():
    assert os.access(LAUNCHER, os.X_OK)
    assert LAUNCHER.read_text().startswith("#!/usr/bin/env python3\n")


def test_run_passes_arguments_and_returns_exit_code(prefix):
    args = ["a", "b c", "--help", "--ros-args", "-p", "x:=1"]
    result = ros2(prefix, "run", "fake_pkg", "echo_args", *args)
    assert result.returncode == 3, result.stderr
    assert result.stdout.splitlines() == [*args, "FOO="]


def test_run_with_prefix_command(prefix):
    result = ros2(prefix, "run", "--prefix", "env FOO=bar", "fake_pkg", "echo_args", "x")
    assert result.returncode == 3, result.stderr
    assert result.stdout.splitlines() == ["x", "FOO=bar"]


def test_run_unknown_package(prefix):
    result = ros2(prefix, "run", "no_such_pkg", "echo_args")
    assert result.returncode == 1
    assert "Package 'no_such_pkg' not found" in result.stderr


@pytest.mark.parametrize("exe", ["no_such_exe", "data.txt"])
def test_run_unknown_executable_lists_available_ones(prefix, exe):
    result = ros2(prefix, "run", "fake_pkg", exe)
    assert result.returncode == 1
    assert "No executable found" in result.stderr
    assert exe in result.stderr
    assert "echo_args" in result.stderr and "wait_term" in result.stderr
    assert "data.txt" not in result.stderr.split("Available executables:")[1]


def test_run_without_ament_prefix_path(prefix):
    env = _env(prefix)
    del env["AMENT_PREFIX_PATH"]
    result = subprocess.run(
        [sys.executable, str(LAUNCHER), "run", "fake_pkg", "echo_args"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 1
    assert "AMENT_PREFIX_PATH" in result.stderr


def test_sigterm_reaches_the_executable(prefix):
    proc = subprocess.Popen(
        [sys.executable, str(LAUNCHER), "run", "fake_pkg", "wait_term"],
        env=_env(prefix),
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline() == "ready\n"
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 7
    assert out == "got-term\n"


def test_pkg_executables_and_list(prefix):
    result = ros2(prefix, "pkg", "executables", "fake_pkg")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["fake_pkg echo_args", "fake_pkg wait_term"]
    result = ros2(prefix, "pkg", "list")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["fake_pkg"]
    result = ros2(prefix, "pkg", "prefix", "fake_pkg")
    assert result.stdout.strip() == str(prefix)
