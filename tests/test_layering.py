"""The enforced split: every module outside a package's `ros/` sub-package imports without
rclpy (the pure floor), and ROS glue lives only under `ros/`."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("quad_sim", "quad_gc", "quad_rl", "quad_eval")


def pure_modules() -> list[str]:
    names = []
    for pkg in PACKAGES:
        base = ROOT / "ros2_ws" / "src" / pkg
        for path in sorted((base / pkg).rglob("*.py")):
            rel = path.relative_to(base).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            if "ros" not in parts[1:]:
                names.append(".".join(parts))
    for path in sorted((ROOT / "training").glob("*.py")):
        names.append("training" + ("" if path.stem == "__init__" else "." + path.stem))
    return names


def test_the_pure_floor_is_large_and_excludes_ros():
    mods = pure_modules()
    assert len(mods) > 40
    assert "quad_sim.lockstep" in mods and "quad_sim.control_interface" in mods
    assert not any(".ros." in m or m.endswith(".ros") for m in mods)


def test_every_pure_module_imports_with_rclpy_unimportable():
    code = (
        "import importlib, sys\n"
        "sys.modules['rclpy'] = None  # any `import rclpy...` raises ImportError\n"
        f"mods = {pure_modules()!r}\n"
        "bad = []\n"
        "for m in mods:\n"
        "    try:\n"
        "        importlib.import_module(m)\n"
        "    except ImportError as exc:\n"
        "        bad.append(f'{m}: {exc}')\n"
        "print('\\n'.join(bad))\n"
        "sys.exit(1 if bad else 0)\n"
    )
    # The installed packages (QUAD_BENCH_ROOT: tests/conftest.py); from / so that nothing is
    # found through the working directory.
    res = subprocess.run(
        [sys.executable, "-c", code], cwd="/", capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, f"pure modules that need rclpy:\n{res.stdout}{res.stderr[-2000:]}"


def test_the_check_catches_a_module_that_imports_rclpy(tmp_path):
    (tmp_path / "leaky.py").write_text("import rclpy.node\n")
    code = "import sys; sys.modules['rclpy'] = None; import leaky"
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )  # `python -c` finds leaky.py in its working directory
    assert res.returncode != 0 and "rclpy" in res.stderr


def test_rclpy_is_imported_only_under_ros_subpackages():
    offenders = []
    for pkg in PACKAGES:
        for path in (ROOT / "ros2_ws" / "src" / pkg / pkg).rglob("*.py"):
            rel = path.relative_to(ROOT / "ros2_ws" / "src" / pkg / pkg)
            if rel.parts[0] == "ros":
                continue
            text = path.read_text()
            if "import rclpy" in text or "from rclpy" in text:
                offenders.append(str(rel))
    assert offenders == [], f"rclpy imported outside ros/: {offenders}"


def test_no_module_edits_sys_path():
    """The packages are installed into .venv (./bootstrap.sh setup), so no script or module
    puts the checkout on sys.path itself."""
    import re

    edit = re.compile(r"sys\.path(\.insert|\.append|\.extend|\[:0\]\s*=|\s*[+]?=)")
    offenders = []
    for folder in ("training", "bench", "tests", "tools", "ros2_ws/src"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path == Path(__file__).resolve() or "/build/" in str(path):
                continue
            if edit.search(path.read_text()):
                offenders.append(str(path.relative_to(ROOT)))
    if edit.search((ROOT / "tools" / "ros2" / "ros2").read_text()):
        offenders.append("tools/ros2/ros2")
    assert offenders == [], f"sys.path edited in {offenders}"
