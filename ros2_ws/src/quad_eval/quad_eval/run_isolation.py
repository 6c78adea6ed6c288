"""What keeps two runs on one machine apart, and a run's children tied to it (pure: no rclpy).

* `DomainLease`: a ROS_DOMAIN_ID of the run's own. Each benchmark takes a free domain from
  DOMAIN_RANGE by holding an exclusive `flock` on `<lock dir>/domain-<id>.lock` for its whole
  life (the kernel drops the lock when the process dies, even on `kill -9`, so a crashed run
  never leaks its domain). Two benchmarks started at the same instant cannot get the same id.
* `child_preexec`: run in each child between fork and exec: its own process group, default
  SIGINT, and PR_SET_PDEATHSIG = SIGTERM, so a child is told to shut down (cleanly: the recorder
  closes its bag) as soon as the benchmark dies, however it dies.
* `OWNER_ENV`: the benchmark's pid in each child's environment; `owner_alive` is the heartbeat
  every node checks (quad_sim.ros.spin.run_node) in case the death signal was lost (a wrapper
  process between the two, a non-Linux kernel).
"""

import ctypes
import errno
import fcntl
import os
import signal
import tempfile
from pathlib import Path

from quad_sim.process_owner import OWNER_ENV, owner_alive  # noqa: F401 (re-exported)

DOMAIN_RANGE = tuple(range(210, 233)) + tuple(range(101, 110))
"""Domain IDs a benchmark picks from (32 runs at once). Fast DDS maps domain d to UDP ports
7400 + 250 d + ..., valid up to d = 232; 0 (the default) and the low ids people choose by hand
are left alone, and so are the test suite's (1..100 per session, 110..209 per test)."""
PR_SET_PDEATHSIG = 1


class DomainLease:
    """An exclusive lease on one ROS domain id (see the module docstring)."""

    def __init__(self, domain_id: int, fd: int | None, path: Path | None):
        self.domain_id, self._fd, self.path = domain_id, fd, path

    @classmethod
    def acquire(cls, lock_dir: str | Path | None = None, candidates=DOMAIN_RANGE,
                start: int | None = None) -> "DomainLease":
        """The first free id of `candidates`, scanning from a pid-derived offset (so concurrent
        runs rarely contend for the same file). Raises RuntimeError when all are taken."""
        lock_dir = Path(lock_dir or os.environ.get("QUAD_BENCH_LOCK_DIR")
                        or Path(tempfile.gettempdir()) / "quad_bench_domains")
        lock_dir.mkdir(parents=True, exist_ok=True)
        ids = list(candidates)
        offset = (os.getpid() if start is None else start) % len(ids)
        for d in ids[offset:] + ids[:offset]:
            path = lock_dir / f"domain-{d}.lock"
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return cls(d, fd, path)
        raise RuntimeError(f"no free ROS domain id: all {len(ids)} of the benchmark's are "
                           f"held by active runs (locks in {lock_dir}); pass --domain-id")

    @classmethod
    def fixed(cls, domain_id: int) -> "DomainLease":
        return cls(domain_id, None, None)

    def release(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _prctl():
    """libc's prctl, or None where there is none (not Linux)."""
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def set_parent_death_signal(sig: int = signal.SIGTERM) -> bool:
    """Ask the kernel to send `sig` to this process when its parent dies (Linux); False where
    prctl is unavailable."""
    prctl = _prctl()
    return prctl is not None and prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0


def child_preexec(parent_pid: int):
    """A preexec_fn for subprocess.Popen (see the module docstring). libc is looked up here, in
    the parent: between fork and exec the child of a threaded process (rclpy) must not dlopen."""
    prctl = _prctl()

    def preexec():
        os.setpgid(0, 0)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        if prctl is not None:
            prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        if os.getppid() != parent_pid:  # the parent died before prctl took effect
            os.kill(os.getpid(), signal.SIGTERM)
    return preexec
