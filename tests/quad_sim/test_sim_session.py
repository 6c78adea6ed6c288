"""The simulator's lockstep handshake and episodes as pure code: every edge case in ms."""

import json
import math

import pytest
import torch

from quad_sim.dynamics import step
from quad_sim.sim_session import (
    FIRST_EPISODE_START_NS,
    EpisodeEnd,
    EpisodeStart,
    Event,
    PublishState,
    SimSession,
)

PARAMS = dict(
    vehicle="quadrotor",
    dynamics="simple",
    dr_level=0.0,
    task="hover",
    seed=0,
    episode_index=0,
    purpose="eval",
    track="auto",
    steps=3,
    label="test",
)
HOVER = (0.8 * 9.81, 0.0, 0.0, 0.0)  # close to hover: stays finite


class Clock:
    def __init__(self):
        self.t = 0.0

    def wall_ns(self):
        return int(self.t * 1e9)

    def monotonic(self):
        return self.t


def session(mode="lockstep", **kw):
    clock = Clock()
    s = SimSession(
        mode,
        0.01,
        0.02,
        torch.float64,
        command_topic="/quad/cmd_wrench",
        wall_ns=clock.wall_ns,
        monotonic_s=clock.monotonic,
        **kw,
    )
    return s, clock


def kinds(outputs):
    return [type(o).__name__ for o in outputs]


def hover_command(s):
    mass = float(s.plant.mass[0])
    return (mass * 9.81, 0.0, 0.0, 0.0)


def test_start_publishes_the_event_then_the_first_state_and_awaits_step_0():
    s, _ = session()
    ok, text, out = s.start(PARAMS)
    assert ok and kinds(out) == ["EpisodeStart", "PublishState"]
    event = json.loads(text)
    assert event["start_ns"] == FIRST_EPISODE_START_NS and event["steps"] == 3
    assert out[1].stamp_ns == FIRST_EPISODE_START_NS and out[1].control_step
    assert s.awaiting_ns == FIRST_EPISODE_START_NS


def test_the_awaited_command_runs_one_control_step_of_two_physics_ticks():
    s, _ = session()
    s.start(PARAMS)
    out = s.on_command(FIRST_EPISODE_START_NS, hover_command(s))
    assert [o.stamp_ns for o in out] == [
        FIRST_EPISODE_START_NS + 10_000_000,
        FIRST_EPISODE_START_NS + 20_000_000,
    ]
    assert [o.control_step for o in out] == [False, True]
    assert s.awaiting_ns == FIRST_EPISODE_START_NS + 20_000_000
    # zero-order hold: both physics ticks used the command, as two dynamics steps do
    s2, _ = session()
    s2.start(PARAMS)
    expected = s2.state
    command = torch.tensor([hover_command(s2)], dtype=torch.float64)
    for _ in range(2):
        expected = step(s2.plant, expected, command, s2.dynamics)
    assert torch.equal(out[-1].state.position_w, expected.position_w)
    assert torch.equal(out[-1].state.omega_b, expected.omega_b)


def test_an_exact_repeat_of_the_applied_command_is_harmless_any_other_off_stamp_is_stale():
    s, _ = session()
    s.start(PARAMS)
    hover = hover_command(s)
    s.on_command(FIRST_EPISODE_START_NS, hover)
    # The controller's answer to a state the watchdog re-offered: the same command again.
    assert s.on_command(FIRST_EPISODE_START_NS, list(hover)) == []
    assert s.faults["stale"] == 0 and s.k_phys == 2
    # Another wrench for the answered stamp (a second controller) and a future stamp are stale;
    # the first is reported with both stamps, the rest only counted.
    other = [hover[0] * 0.5, 0.0, 0.0, 0.0]
    [event] = s.on_command(FIRST_EPISODE_START_NS, other)
    assert event.kind == "stale_command" and str(FIRST_EPISODE_START_NS) in event.detail
    assert f"awaited stamp {FIRST_EPISODE_START_NS + 20_000_000} ns" in event.detail
    assert s.on_command(FIRST_EPISODE_START_NS + 60_000_000, hover) == []  # future
    assert s.faults["stale"] == 2 and s.k_phys == 2


def test_episode_ends_completed_after_its_steps_and_the_next_starts_later():
    s, _ = session()
    s.start(PARAMS)
    out = []
    for k in range(3):
        out = s.on_command(FIRST_EPISODE_START_NS + k * 20_000_000, hover_command(s))
    end = out[-1]
    assert isinstance(end, EpisodeEnd) and end.event["status"] == "completed"
    assert end.event["steps_done"] == 3 and s.episode is None and s.awaiting_ns is None
    assert end.event["end_ns"] == FIRST_EPISODE_START_NS + 60_000_000
    assert s.on_command(end.event["end_ns"], hover_command(s)) == []  # between episodes
    ok, text, _ = s.start(PARAMS)
    assert json.loads(text)["start_ns"] == end.event["end_ns"] + 20_000_000
    assert json.loads(text)["episode_id"] == 1


def test_late_subscriber_gets_the_state_again_then_a_missing_command_aborts():
    s, clock = session()
    s.start(PARAMS)
    clock.t = 1.0
    assert s.watchdog(5.0) == []
    clock.t = 2.6  # past half the timeout: re-offer the awaited state, once
    out = s.watchdog(5.0)
    assert kinds(out) == ["PublishState"] and out[0].stamp_ns == FIRST_EPISODE_START_NS
    assert s.watchdog(5.0) == []
    clock.t = 5.1
    out = s.watchdog(5.0)
    assert kinds(out) == ["Event", "EpisodeEnd"]
    assert out[0].kind == "timeout" and "/quad/cmd_wrench" in out[0].detail
    assert out[1].event["status"] == "aborted" and "control step 0" in out[1].event["error"]


def test_reset_during_an_episode_aborts_it_first():
    s, _ = session()
    s.start(PARAMS)
    ok, _, out = s.start(PARAMS)
    assert ok and kinds(out)[:2] == ["EpisodeEnd", "EpisodeStart"]
    assert out[0].event["status"] == "aborted" and out[0].event["episode_id"] == 0


def test_a_bad_episode_is_refused_with_the_reason():
    s, _ = session()
    ok, why, out = s.start(dict(PARAMS, vehicle="no-such-vehicle"))
    assert not ok and "no-such-vehicle" in why and out == [] and s.episode is None


def test_non_finite_command_fails_the_episode_as_the_batched_rollout_does():
    s, _ = session()
    s.start(PARAMS)
    out = s.on_command(FIRST_EPISODE_START_NS, (math.nan, 0.0, 0.0, 0.0))
    assert isinstance(out[0], Event) and out[0].kind == "non_finite_command"
    failed_state, end = out[-2], out[-1]
    assert isinstance(failed_state, PublishState)  # the non-finite state is published, then
    assert failed_state.stamp_ns == FIRST_EPISODE_START_NS + 10_000_000  # the episode ends
    assert bool(failed_state.state.failed[0])  # (the dynamics freeze a failed vehicle)
    assert isinstance(end, EpisodeEnd) and end.event["status"] == "failed"
    assert end.event["failed_step"] == 0 and end.event["faults"]["non_finite"] == 1
    assert "non-finite command" in end.event["error"]


def test_out_of_range_command_is_reported_once_and_applied():
    s, _ = session()
    s.start(dict(PARAMS, steps=5))
    big = (1e3, 0.0, 0.0, 0.0)
    first = s.on_command(FIRST_EPISODE_START_NS, big)
    second = s.on_command(s.awaiting_ns, big)
    assert [o.kind for o in first if isinstance(o, Event)] == ["out_of_range_command"]
    assert not any(isinstance(o, Event) for o in second)
    assert s.faults["out_of_range"] == 2


def test_realtime_ticks_count_dropped_commands_and_latency():
    s, clock = session("realtime")
    ok, _, out = s.start(dict(PARAMS, steps=4), now_ns=lambda: FIRST_EPISODE_START_NS + 5)
    assert s.start_ns == FIRST_EPISODE_START_NS + 5  # never starts in the past
    assert s.awaiting_ns is None
    for o in out:  # what the node does right before publishing a state
        if isinstance(o, PublishState):
            s.publishing(o)
    for tick in range(8):
        clock.t += 0.01
        if tick == 1:  # answer control step 0 only (published at t = 0), at t = 23 ms
            clock.t += 0.003
            assert s.on_command(s.start_ns, HOVER) == []
        out = s.realtime_tick()
        for o in out:
            if isinstance(o, PublishState):
                s.publishing(o)
    end = out[-1]
    assert isinstance(end, EpisodeEnd) and end.event["status"] == "completed"
    timing = end.event["timing"]
    assert timing["dropped_commands"] == 2  # steps 1 and 2 unanswered (step 3 is the last)
    assert timing["latency_ms"]["count"] == 1
    assert timing["latency_ms"]["p50"] == pytest.approx(23.0, abs=1e-6)
    assert timing["period_ms"]["count"] == 7
    assert timing["period_ms"]["max"] == pytest.approx(13.0, abs=1e-6)  # the late tick
    assert timing["jitter_ms"]["max"] == pytest.approx(3.0, abs=1e-6)
    assert s.on_command(0, HOVER) == []  # no episode: ignored


def test_realtime_command_stamped_before_the_episode_is_stale():
    s, _ = session("realtime")
    s.start(PARAMS)
    assert s.on_command(s.start_ns - 20_000_000, HOVER) == []
    assert s.faults["stale"] == 1


def test_control_dt_must_be_a_whole_multiple_of_physics_dt():
    with pytest.raises(ValueError, match="whole multiple"):
        SimSession("lockstep", 0.01, 0.025)


def test_start_event_carries_what_names_the_episode():
    s, _ = session(run_id="run-7")
    _, text, out = s.start(PARAMS)
    e = json.loads(text)
    assert isinstance(out[0], EpisodeStart)
    assert (e["task"], e["vehicle"], e["track"], e["run_id"], e["label"]) == (
        "hover",
        "quadrotor",
        "com",
        "run-7",
        "test",
    )
    assert e["control_dt"] == 0.02 and e["physics_dt"] == 0.01


def test_stop_aborts_and_a_command_restarts_the_watchdog():
    s, clock = session()
    s.start(dict(PARAMS, steps=5))
    clock.t = 2.0
    s.on_command(FIRST_EPISODE_START_NS, hover_command(s))  # step 1 awaited from t = 2 s
    clock.t = 4.0
    assert s.watchdog(5.0) == []  # 2 s into the new wait: no re-send yet
    clock.t = 4.6
    assert kinds(s.watchdog(5.0)) == ["PublishState"]
    [end] = s.end("aborted", "stopped by the stop service")
    assert end.event["status"] == "aborted" and end.event["steps_done"] == 1
    assert s.watchdog(5.0) == [] and s.end("aborted") == []
