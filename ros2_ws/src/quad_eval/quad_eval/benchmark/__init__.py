"""`ros2 run quad_eval benchmark`: N episodes per controller through the ROS node stack, one
module per concern:

- cli: the options, every check before anything starts, `main` (the console entry point)
- specs: what runs: the controllers (`--controllers`) and the node serving a task's reference
- orchestration: one run: its isolation (ROS domain, run id, metadata), the nodes in order,
  the episodes, an interrupt that keeps what was recorded
- report: what the bag says: the table, metrics.csv, summary.md, figures, and the exit code

The ROS side lives under quad_eval.ros: node hosting (quad_eval.ros.hosting: node processes,
or all nodes in this process) and the graph client (quad_eval.ros.orchestrator: parameters,
reset, episode events). Nothing in this sub-package needs rclpy.
"""

import threading


class BenchmarkError(Exception):
    """Why the benchmark stops: printed as one line 'benchmark: ERROR: ...', exit code 1."""


INTERRUPTED = threading.Event()
"""Set by raise_interrupt: a KeyboardInterrupt raised while a native (pybind11) call was
converting a callback's arguments reaches the caller as another exception (RuntimeError
'Unable to convert call argument'); this flag tells that it was the interrupt."""


def raise_interrupt(signum, frame):
    """SIGINT / SIGTERM handler: unwind like Ctrl-C (stop the nodes, keep what was recorded)."""
    INTERRUPTED.set()
    raise KeyboardInterrupt
