"""Session-wide test environment.

Set while this file is imported, i.e. before any test module (or a node it starts as a
subprocess) can initialise rclpy:

- ROS_LOG_DIR: a fresh temporary directory (removed after a passing session, kept and reported
  after a failing one);
- ROS_DOMAIN_ID: one per test session (and per pytest-xdist worker), 1..100 derived from the PID,
  so concurrent test runs on one machine do not see each other's nodes;
- ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: test nodes never discover peers on the network;
- QUAD_BENCH_ROOT: this checkout, so that every process a test starts (nodes, CLIs) imports the
  packages under test through .venv's path file (./bootstrap.sh setup), also from a .venv that
  another checkout made. In this process, pytest's `pythonpath` (pyproject.toml) does the same.

torch is deliberately not touched here (no thread-count or default-dtype changes).
"""

import os
import shutil
import tempfile
from pathlib import Path

import pytest

_ROS_LOG_DIR = tempfile.mkdtemp(prefix="quad-bench-test-ros-log-")
os.environ["ROS_LOG_DIR"] = _ROS_LOG_DIR
os.environ["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_STATIC_PEERS", None)
os.environ["QUAD_BENCH_ROOT"] = str(Path(__file__).resolve().parents[1])


def pytest_report_header(config):
    return (
        f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} ROS_LOG_DIR={_ROS_LOG_DIR} "
        f"AMENT_PREFIX_PATH={'set' if os.environ.get('AMENT_PREFIX_PATH') else 'unset'}"
    )


def pytest_sessionfinish(session, exitstatus):
    if exitstatus == pytest.ExitCode.OK or not any(os.scandir(_ROS_LOG_DIR)):
        shutil.rmtree(_ROS_LOG_DIR, ignore_errors=True)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if exitstatus != pytest.ExitCode.OK and os.path.isdir(_ROS_LOG_DIR):
        terminalreporter.write_line(f"ROS logs of this session kept in {_ROS_LOG_DIR}")
