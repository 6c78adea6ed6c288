"""The heartbeat that ties a node to the run that started it (pure: no rclpy).

A benchmark puts its pid in each child's environment (OWNER_ENV); every node started through
quad_sim.ros.spin.run_node checks `owner_alive` twice a second and shuts down (cleanly: the
recorder closes its bag) once the owner is gone, so a `kill -9`ed benchmark leaves no node
behind even where the parent-death signal (quad_eval.run_isolation) was lost.
"""

import os

OWNER_ENV = "QUAD_BENCH_OWNER_PID"


def owner_pid() -> int:
    """The owner's pid from the environment (0: none)."""
    try:
        return int(os.environ.get(OWNER_ENV, "0"))
    except ValueError:
        return 0


def owner_alive(pid: int) -> bool:
    """True while process `pid` exists (the heartbeat of a run's children)."""
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie counts as dead: its children must not outlive it
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True
