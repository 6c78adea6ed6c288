"""Node entry point: spin one node, report a start-up error in one line (exit 2), shut down
cleanly on SIGINT / SIGTERM or when the run that started it is gone."""

import sys
import time
from collections.abc import Callable
from typing import Any

from quad_sim.process_owner import owner_alive, owner_pid
from quad_sim.ros.params import StartupError


def run_node(make_node: Callable[[], Any], name: str, args=None) -> int:
    """Spin one node the way the ROS 2 demos do; a StartupError (or ValueError /
    FileNotFoundError from the pure packages) is reported in one clear line, exit code 2.
    SIGINT and SIGTERM shut the node down cleanly (its destroy_node runs)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = make_node()
        executor = make_executor()
        executor.add_node(node)
        # spin_once in a loop, not spin(): the EventsExecutor's spin() does not return when
        # SIGINT / SIGTERM shut the context down; rclpy.ok() turns False then.
        owner, next_check = owner_pid(), 0.0
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
            if owner and time.monotonic() >= next_check:
                next_check = time.monotonic() + 0.5
                if not owner_alive(owner):
                    print(
                        f"[{name}] the run that started this node (pid {owner}) is gone: "
                        "shutting down",
                        file=sys.stderr,
                        flush=True,
                    )
                    break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (StartupError, ValueError, FileNotFoundError, KeyError) as exc:
        print(f"[{name}] ERROR: {exc}", file=sys.stderr, flush=True)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def make_executor():
    """rclpy's EventsExecutor (C++; a fraction of the per-callback overhead of the default
    SingleThreadedExecutor, which dominated the lockstep loop); QUAD_EXECUTOR=single forces the
    classic one."""
    import os

    import rclpy.executors

    if os.environ.get("QUAD_EXECUTOR", "events") != "single":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except ImportError:
            pass
    return rclpy.executors.SingleThreadedExecutor()
