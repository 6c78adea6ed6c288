"""Measuring where time goes (bench/profile_step.py): the mean wall time of a call, the top
functions of a cProfile by own time, and the kernel launches per control step of a loop
measured under quad_sim.warp_core.count_launches."""

import cProfile
import io
import pstats
import time
from pathlib import Path


def per_call_us(fn, seconds=1.0) -> float:
    """Mean wall time of fn() in µs (after 20 warm-up calls)."""
    for _ in range(20):
        fn()
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()
        calls += 1
    return (time.perf_counter() - start) / calls * 1e6


def top_functions(profile: cProfile.Profile | str, count=25) -> list:
    """[{function, calls, own_s, cumulative_s}] of a profile (or a profile file), the COUNT
    with the most own time first."""
    stats = pstats.Stats(profile, stream=io.StringIO())
    rows = []
    for (file, line, name), (_, calls, own, cum, _) in stats.stats.items():
        where = f"{Path(file).name}:{line}({name})" if line else name
        rows.append((where, calls, own, cum))
    rows.sort(key=lambda r: -r[2])
    return [
        {"function": w, "calls": c, "own_s": round(o, 5), "cumulative_s": round(cu, 5)}
        for w, c, o, cu in rows[:count]
    ]


def launch_summary(record: dict, wall: float, steps: int, n: int) -> dict:
    """Per control step of a measured loop (STEPS control steps of N environments in WALL
    seconds, with RECORD from quad_sim.warp_core.count_launches): its time, env-steps/s, kernel
    launches, the time inside and outside them, and per kernel its launches and µs a launch."""
    launches = sum(e["launches"] for e in record.values())
    inside = sum(e["seconds"] for e in record.values())
    return {
        "n": n,
        "control_steps": steps,
        "us_per_control_step": wall / steps * 1e6,
        "env_steps_per_s": n * steps / wall,
        "launches_per_control_step": launches / steps,
        "us_in_launches_per_control_step": inside / steps * 1e6,
        "us_outside_launches_per_control_step": (wall - inside) / steps * 1e6,
        "kernels": {
            k: {
                "launches_per_step": e["launches"] / steps,
                "us_per_launch": e["seconds"] / e["launches"] * 1e6,
            }
            for k, e in sorted(record.items())
        },
    }


def launches_of(fn, steps: int, n: int) -> dict:
    """launch_summary of one call fn() that runs STEPS control steps of N environments, timed
    and counted under quad_sim.warp_core.count_launches."""
    from quad_sim.warp_core import count_launches

    with count_launches() as record:
        start = time.perf_counter()
        fn()
        wall = time.perf_counter() - start
    return launch_summary(record, wall, steps, n)
