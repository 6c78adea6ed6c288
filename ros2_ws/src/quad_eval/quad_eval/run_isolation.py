"""What keeps two runs on one machine apart, and a run's children tied to it (pure: no rclpy).

* `DomainLease`: a ROS_DOMAIN_ID of the run's own. Each benchmark takes a free domain from
  DOMAIN_RANGE by holding an exclusive `flock` on `<lock dir>/domain-<id>.lock` for its whole
  life (the kernel drops the lock when the process dies, even on `kill -9`, so a crashed run
  never leaks its domain). Two benchmarks started at the same instant cannot get the same id.
  The lock files live in a directory of this user's own (mode 0700), are opened without
  following symbolic links, and a file this process did not create is never truncated.
* `node_environment`: the environment a run's nodes (and the benchmark itself) get: DDS
  discovery on this machine only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and a Fast DDS
  profile that listens on loopback and shared memory only, unless the user set either.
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
import stat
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
    def acquire(
        cls, lock_dir: str | Path | None = None, candidates=DOMAIN_RANGE, start: int | None = None
    ) -> "DomainLease":
        """The first free id of `candidates`, scanning from a pid-derived offset (so concurrent
        runs rarely contend for the same file). Raises RuntimeError when all are taken, or when
        the lock directory or a lock file is not this user's own (a link, another owner)."""
        lock_dir = private_dir(
            lock_dir or os.environ.get("QUAD_BENCH_LOCK_DIR") or default_lock_dir()
        )
        ids = list(candidates)
        offset = (os.getpid() if start is None else start) % len(ids)
        for d in ids[offset:] + ids[:offset]:
            path = lock_dir / f"domain-{d}.lock"
            fd, created = _open_lock_file(path)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            if created:  # who holds it, for a curious user (never written into a found file)
                os.write(fd, f"{os.getpid()}\n".encode())
            return cls(d, fd, path)
        raise RuntimeError(
            f"no free ROS domain id: all {len(ids)} of the benchmark's are "
            f"held by active runs (locks in {lock_dir}); pass --domain-id"
        )

    @classmethod
    def fixed(cls, domain_id: int) -> "DomainLease":
        return cls(domain_id, None, None)

    def release(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def default_lock_dir() -> Path:
    """<tmp>/quad_bench_domains-<uid>: one per user, so no other user can plant files in it."""
    return Path(tempfile.gettempdir()) / f"quad_bench_domains-{os.getuid()}"


def private_dir(path) -> Path:
    """`path` as a directory of this user's own with mode 0700 (made so when missing); raises
    RuntimeError when it is a symbolic link, not a directory, or owned by another user."""
    path = Path(path)
    try:
        path.mkdir(mode=0o700, parents=True)
    except FileExistsError:
        pass
    st = os.lstat(path)
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        raise RuntimeError(
            f"lock directory {path} is a symbolic link or not a directory: "
            "refusing it (remove it or set QUAD_BENCH_LOCK_DIR)"
        )
    if st.st_uid != os.getuid():
        raise RuntimeError(
            f"lock directory {path} belongs to uid {st.st_uid}, not to you "
            f"(uid {os.getuid()}): refusing it (set QUAD_BENCH_LOCK_DIR)"
        )
    if stat.S_IMODE(st.st_mode) != 0o700:
        os.chmod(path, 0o700)
    return path


def _open_lock_file(path: Path) -> tuple[int, bool]:
    """(fd, created) of a lock file: created here (O_EXCL) or an existing regular file of this
    user, never through a symbolic link (O_NOFOLLOW) and never truncated."""
    flags = os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC
    try:
        return os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o600), True
    except FileExistsError:
        pass
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise RuntimeError(f"lock file {path} is a symbolic link: refusing it") from None
        raise
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or st.st_uid != os.getuid():
        os.close(fd)
        raise RuntimeError(f"lock file {path} is not a regular file of yours: refusing it")
    return fd, False


DISCOVERY_RANGE_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"
PROFILES_ENVS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
LOCALHOST_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- quad_bench: a run's participants listen on shared memory and loopback UDP only -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>quad_bench_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>quad_bench_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="quad_bench_localhost" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>quad_bench_shm</transport_id>
          <transport_id>quad_bench_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
"""Fast DDS profile (XML) of a run: shared memory + UDPv4 on 127.0.0.1 only (other RMWs ignore
it). With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps 8.4 adds a UDPv4 transport of
its own whose (ephemeral, send-only) sockets stay on every interface."""


def node_environment(env: dict, profile_dir: Path) -> dict:
    """`env` for a run's nodes: discovery on this machine only and the loopback Fast DDS
    profile (written as <profile_dir>/fastdds_localhost.xml), each unless `env` sets it."""
    env = dict(env)
    if not env.get(DISCOVERY_RANGE_ENV):
        env[DISCOVERY_RANGE_ENV] = "LOCALHOST"
    if not any(env.get(k) for k in PROFILES_ENVS):
        path = Path(profile_dir) / "fastdds_localhost.xml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(LOCALHOST_PROFILE)
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path)
    return env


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
