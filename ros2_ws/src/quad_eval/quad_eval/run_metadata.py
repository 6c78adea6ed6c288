"""Metadata of a run (what a bag and a runs/<name>/ folder record about how they were made)."""

import datetime
import platform
import subprocess
import sys
from pathlib import Path

OUTPUT_PATHSPECS = (
    ":(top,exclude)*/config/gains/*",
    ":(top,exclude)*/config/policies/*",
    ":(top,exclude)campaign/*",
)
"""Shipped gain and policy files and the RL campaign's run folders are outputs, not code:
writing one (a tuning study, a training run, a campaign checkpoint) must not make the next
run's provenance dirty. Anchored at the top of the repository
('top'): a plain exclude pattern is relative to the working directory git runs in."""


def git_commit(start: Path | None = None) -> dict:
    """{'commit': sha or None, 'dirty': bool or None} of the repository holding `start`.

    'dirty' means a tracked file other than a shipped gain or policy file differs from HEAD."""
    cwd = str(start or Path(__file__).resolve().parent)
    try:
        sha = (
            subprocess.run(
                ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=5
            ).stdout.strip()
            or None
        )
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", ":/", *OUTPUT_PATHSPECS],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout
        return {"commit": sha, "dirty": bool(status.strip()) if sha else None}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def commit_label(start: Path | None = None) -> str:
    """'<sha>', '<sha>-dirty' or 'unknown': the one-string form of git_commit()."""
    info = git_commit(start)
    if info["commit"] is None:
        return "unknown"
    return info["commit"] + ("-dirty" if info["dirty"] else "")


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in ("torch", "numpy", "rosbags"):
        try:
            module = __import__(name)
            out[name] = getattr(module, "__version__", "?")
        except ImportError:
            out[name] = None
    return out


def run_metadata(**fields) -> dict:
    """The common part (time, host, command line, commit, versions) plus `fields`."""
    return {
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "host": platform.node(),
        "command": " ".join(sys.argv),
        **git_commit(),
        "versions": versions(),
        **fields,
    }


def write_bench_record(out_dir: Path, name: str, record: dict) -> Path:
    """Write a benchmark's RECORD as <out_dir>/<name>.json (whole or not at all), with the
    common metadata (time, host, command, commit, versions) and the load average at the end
    added, and say where; returns the path."""
    import json
    import os

    from quad_sim.atomic_file import atomic_write_text

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.json"
    full = {**run_metadata(benchmark=name), "loadavg_at_end": list(os.getloadavg()), **record}
    atomic_write_text(path, json.dumps(full, indent=1, default=str) + "\n")
    print(f"wrote {path}")
    return path
