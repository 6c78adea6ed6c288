"""Episode events of synthetic recorder-like bags (tests that write a bag by hand): the 'end'
event of an episode that completed every step."""

DT_NS = 20_000_000
"""One control period (0.02 s) in ns."""


def completed_end(eid, index, start_ns, steps, label="pd", timing=None) -> dict:
    """The keyword arguments of quad_sim.lockstep.episode_event for the end of episode EID
    (run index INDEX) that started at START_NS and completed all its STEPS control steps."""
    return dict(
        event="end",
        episode_id=eid,
        status="completed",
        error=None,
        steps_done=steps,
        failed_step=-1,
        end_ns=start_ns + steps * DT_NS,
        faults={"non_finite": 0, "out_of_range": 0, "stale": 0},
        timing=timing or {"wall_s": 1.0},
        label=label,
        index=index,
        run_id="r",
    )
