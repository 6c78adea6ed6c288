"""A controller node's control-step bookkeeping as pure code: every edge case in ms."""

from quad_sim.control_session import BUFFER, Act, ControlSession, Rejected, Resend, Reset

START = 1_000_000_000
DT = 20_000_000  # control period, ns
EPISODE = dict(
    event="start", episode_id=0, start_ns=START, control_dt=0.02, steps=3, vehicle="quadrotor"
)


def lockstep(**kw):
    return ControlSession("lockstep", False, "quadrotor", **kw)


def acts(actions):
    return [a for a in actions if isinstance(a, Act)]


def test_acts_when_state_and_reference_of_a_step_have_both_arrived():
    s = lockstep()
    assert s.on_episode(EPISODE) == [Reset()]
    assert s.on_state(START, "odom0") == []
    [act] = s.on_reference(START, "ref0")
    assert (act.stamp_ns, act.time_s, act.state, act.reference) == (START, 0.0, "odom0", "ref0")
    [act] = acts(s.on_reference(START + DT, "ref1") + s.on_state(START + DT, "odom1"))
    assert act.time_s == 0.02


def test_late_subscriber_messages_before_the_episode_event_are_acted_on_when_it_arrives():
    s = lockstep()
    assert s.on_state(START, "odom0") == [] and s.on_reference(START, "ref0") == []
    out = s.on_episode(EPISODE)
    assert isinstance(out[0], Reset) and [a.state for a in acts(out)] == ["odom0"]


def test_duplicate_state_after_an_answer_resends_the_last_command():
    s = lockstep()
    s.on_episode(EPISODE)
    s.on_reference(START, "ref0")
    [act] = s.on_state(START, "odom0")
    s.sent("cmd0")
    assert s.on_state(START, "odom0") == [Resend("cmd0")]  # the simulator re-offered it
    assert s.on_reference(START, "ref0") == []  # a duplicate reference is not a new step


def test_states_off_the_grid_and_the_final_state_are_not_acted_on():
    s = lockstep()
    s.on_episode(EPISODE)
    s.on_reference(START + DT // 2, "ref")
    assert s.on_state(START + DT // 2, "physics step") == []  # intermediate physics step
    s.on_reference(START + 3 * DT, "ref3")
    assert s.on_state(START + 3 * DT, "final") == []  # k = steps: nothing to command
    assert s.on_state(START + 10 * DT, "other episode") == []  # waits for its episode event


def test_missing_reference_means_no_command():
    s = lockstep()
    s.on_episode(EPISODE)
    assert s.on_state(START, "odom0") == []
    assert s.on_reference(START + DT, "ref of another step") == []


def test_old_or_repeated_episode_events_are_ignored_and_a_new_one_resets():
    s = lockstep()
    s.on_episode(EPISODE)
    assert s.on_episode(EPISODE) == []
    assert s.on_episode(dict(event="end", episode_id=0)) == []
    nxt = dict(EPISODE, episode_id=1, start_ns=START + 4 * DT)
    assert s.on_episode(nxt) == [Reset()] and s.episode.episode_id == 1
    assert s.on_state(START, "stale state of episode 0") == []


def test_an_episode_for_another_vehicle_is_rejected_and_not_acted_on():
    s = lockstep()
    [rej] = s.on_episode(dict(EPISODE, vehicle="aerial_manipulator"))
    assert isinstance(rej, Rejected) and "aerial_manipulator" in rej.reason
    s.on_reference(START, "ref0")
    assert s.on_state(START, "odom0") == []


def test_buffers_are_bounded():
    s = lockstep()
    for k in range(3 * BUFFER):
        s.on_state(START + k * DT, k)
    assert len(s.states) == BUFFER and min(s.states) == START + 2 * BUFFER * DT


def test_realtime_holds_the_latest_reference_and_acts_on_every_grid_state():
    s = ControlSession("realtime", False, "quadrotor")
    s.on_episode(EPISODE)
    assert s.on_state(START, "odom0") == []  # no reference yet
    assert s.on_reference(START, "ref0") == []  # realtime: references never trigger
    [a1] = s.on_state(START + DT, "odom1")
    [a2] = s.on_state(START + 2 * DT, "odom2")
    assert (a1.reference, a2.reference) == ("ref0", "ref0")  # zero-order hold


def test_realtime_uses_a_reference_that_came_before_its_episode_event():
    s = ControlSession("realtime", False, "quadrotor")
    s.on_reference(START, "early ref")
    s.on_episode(EPISODE)
    [act] = s.on_state(START, "odom0")
    assert act.reference == "early ref"


def test_timer_trigger_acts_on_the_latest_state_at_its_own_time():
    s = ControlSession("realtime", True, "quadrotor")
    s.on_episode(EPISODE)
    s.on_reference(START, "ref0")
    assert s.on_timer() == []  # no state yet
    assert s.on_state(START + DT, "odom1") == []  # the timer decides
    [act] = s.on_timer()
    assert act.state == "odom1" and act.time_s == 0.02
    s.sent("cmd1")
    # no newer state: the timer offers the answered one again, so the command is re-sent
    assert s.on_timer() == [Resend("cmd1")]
    s.on_state(START + 2 * DT, "odom2")
    assert [a.state for a in acts(s.on_timer())] == ["odom2"]


def test_a_new_realtime_episode_forgets_the_held_reference():
    s = ControlSession("realtime", False, "quadrotor")
    s.on_episode(EPISODE)
    s.on_reference(START, "ref of episode 0")
    s.on_episode(dict(EPISODE, episode_id=1, start_ns=START + 4 * DT))
    assert s.on_state(START + 5 * DT, "odom") == []  # no reference of episode 1 yet
    s.on_reference(START + 5 * DT, "ref of episode 1")
    [act] = s.on_state(START + 6 * DT, "odom")
    assert act.reference == "ref of episode 1"


def test_a_rejected_vehicle_then_a_valid_episode_acts_again():
    s = lockstep()
    s.on_episode(dict(EPISODE, vehicle="aerial_manipulator"))
    assert s.on_episode(dict(EPISODE, episode_id=1)) == [Reset()]
    s.on_reference(START, "ref0")
    assert len(acts(s.on_state(START, "odom0"))) == 1
