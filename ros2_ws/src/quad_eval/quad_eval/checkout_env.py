"""The environment of a child process that imports another checkout's packages (benchmarks
comparing a baseline checkout with this one in the same run, under the same load)."""

import os
from pathlib import Path

PACKAGES = ("quad_eval", "quad_rl", "quad_gc", "quad_sim")


def checkout_environment(root: Path | None, base: dict | None = None) -> dict:
    """A copy of `base` (default os.environ) whose Python imports the quad_* packages and
    training/, bench/, tests/ of checkout `root` first (PYTHONPATH and QUAD_BENCH_ROOT);
    root None: unchanged. The colcon overlay env.sh puts on PYTHONPATH points at this
    checkout's sources, so it is replaced, not appended to."""
    env = dict(os.environ if base is None else base)
    if root is None:
        return env
    root = Path(root).resolve()
    if not (root / "ros2_ws" / "src" / "quad_sim").is_dir():
        raise ValueError(f"baseline checkout {root} has no ros2_ws/src/quad_sim")
    paths = [str(root / "ros2_ws" / "src" / p) for p in PACKAGES] + [str(root)]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    env["QUAD_BENCH_ROOT"] = str(root)
    return env
