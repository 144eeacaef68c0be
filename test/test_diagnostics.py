"""Tests of baxter_dac.diagnostics: the controller's status level, message and lines from a snapshot."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_dac.diagnostics import (
    ROBOT_STATE_STALE_S,
    START_GRACE_S,
    CommanderWatch,
    Level,
    PeriodStats,
    RateGate,
    Snapshot,
    loop_status,
)
from baxter_dac.loop import Mode
from baxter_dac.robot_policy import RobotState

ENABLED = RobotState(True, False, False, 0, 0)
TOPICS = {"states": "/s", "command": "/c", "robot_state": "/r"}


def _snap(**kw: object) -> Snapshot:
    base = Snapshot(Mode.ACTIVE, "tracking", 100.0, 100.0, 0, 0, 10, 0.5, 1, 1, 1, ENABLED, 0.1, "torque", {},
                    10.0, TOPICS)
    return dataclasses.replace(base, **kw)


def test_a_healthy_loop_is_ok_and_lists_its_counts() -> None:
    """ACTIVE with one reader, one publisher each and an enabled robot: OK, the lines carry the values."""
    st = loop_status(_snap(rejects={("/s", "position jump"): 3}))
    assert st.level is Level.OK and st.message == "ACTIVE: tracking"
    values = dict(st.values)
    assert values["control rate [Hz]"] == "100.0" and values["robot (/r)"] == "enabled"
    assert values["rejected /s: position jump"] == "3"


@pytest.mark.parametrize(("kw", "level"), [
    ({"mode": Mode.HOLD, "reason": "stale"}, Level.WARN),
    ({"mode": Mode.HOLD, "reason": "tracking fault, no re-entry"}, Level.ERROR),
    ({"state_publishers": 2}, Level.WARN),
    ({"commanders": 2}, Level.WARN),
    ({"command_readers": 0}, Level.ERROR),
    ({"robot": None}, Level.ERROR),
    ({"robot": RobotState(False, False, False, 0, 0)}, Level.WARN),
])
def test_each_problem_sets_its_level(kw: dict, level: Level) -> None:
    """Every row of the status table raises the level it names."""
    assert loop_status(_snap(**kw)).level is level


def test_missing_peers_count_only_after_the_start_grace() -> None:
    """No reader at uptime just below START_GRACE_S: OK; just above: ERROR with the problem in the message."""
    assert loop_status(_snap(command_readers=0, uptime_s=START_GRACE_S * 0.99)).level is Level.OK
    st = loop_status(_snap(command_readers=0, uptime_s=START_GRACE_S * 1.01))
    assert st.level is Level.ERROR and "nobody subscribes to /c" in st.message


def test_a_robot_state_is_stale_just_after_its_limit() -> None:
    """/robot/state of age just below the limit is current; just above, stale (ERROR, age in the line)."""
    assert loop_status(_snap(robot_age_s=ROBOT_STATE_STALE_S * 0.99)).level is Level.OK
    st = loop_status(_snap(robot_age_s=ROBOT_STATE_STALE_S * 1.01))
    assert st.level is Level.ERROR and "last 2.0 s ago" in dict(st.values)["robot (/r)"]


def test_period_stats_give_rate_and_headroom_and_restart() -> None:
    """Two steps in 0.5 s: 4 Hz; headroom from the peak |τ|; the next window starts empty (headroom 1)."""
    s = PeriodStats(0.0)
    s.stepped(np.array([10.0, -25.0, 0, 0, 0, 0, 0]))
    s.stepped(np.array([-20.0, 5.0, 0, 0, 0, 0, 0]))
    rate, room = s.take(0.5, np.full(7, 50.0))
    assert rate == pytest.approx(4.0) and room == pytest.approx(0.5)
    assert s.take(1.0, np.full(7, 50.0)) == (0.0, 1.0)


def test_rate_gate_opens_once_per_period() -> None:
    """Due at the first call, not again before one period, again just after."""
    g = RateGate(0.04)
    assert g.due(1.0) and not g.due(1.0399) and g.due(1.0401)


def test_the_commander_count_is_logged_at_its_changes_only() -> None:
    """A second publisher: one warning; the same count again: nothing; back to one: one info line."""
    w = CommanderWatch("/c")
    assert w.update(1) is None
    level, text = w.update(2)
    assert level == "warning" and "2 publishers on /c" in text
    assert w.update(2) is None
    assert w.update(1)[0] == "info"


def test_another_commander_is_a_cause_to_hold_unless_the_hold_is_off() -> None:
    """hold_cause: None with one publisher; the topic and count with two or more; never with hold=False."""
    w = CommanderWatch("/c")
    assert w.hold_cause() is None
    assert "holding the measured position in POSITION_MODE" in w.update(2)[1]
    assert w.hold_cause() == "another node publishes on /c (2 publishers)"
    w.update(3)
    assert w.hold_cause() == "another node publishes on /c (3 publishers)"
    w.update(1, 100.0)
    assert w.hold_cause(100.0) is None
    off = CommanderWatch("/c", hold=False)
    assert "whichever command came last" in off.update(2)[1] and off.hold_cause() is None


def test_the_commander_hold_outlasts_the_other_publisher_by_the_clear_time_on_both_sides() -> None:
    """Seen at t=10: held while present and until t=10+clear_s (exclusive); a publisher that flaps keeps it held."""
    from baxter_dac.diagnostics import COMMANDER_CLEAR_S

    w = CommanderWatch("/c")
    assert w.update(1, 9.8) is None and w.hold_cause(9.8) is None
    w.update(2, 10.0)
    w.update(1, 10.2)
    gone = f"another node published on /c less than {COMMANDER_CLEAR_S:g} s ago"
    assert w.hold_cause(10.2) == gone
    assert w.hold_cause(10.0 + COMMANDER_CLEAR_S - 1e-6) == gone
    assert w.hold_cause(10.0 + COMMANDER_CLEAR_S) is None
    for k in range(8):  # 0.5 s on, 0.5 s off: each sample that sees it renews the hold
        w.update(2 if k % 2 == 0 else 1, 20.0 + 0.5 * k)
        assert w.hold_cause(20.0 + 0.5 * k) is not None
    assert w.hold_cause(5.0) is None  # a time before the last sighting (a clock reset) does not hold


@pytest.mark.parametrize(("rate", "control", "every"), [(0.0, 100.0, 0), (-1.0, 100.0, 0), (50.0, 100.0, 2),
                                                         (100.0, 100.0, 1), (150.0, 100.0, 1), (50.0, 1000.0, 20),
                                                         (30.0, 100.0, 3), (100.0, 1000.0, 10)])
def test_periods_per_sample_counts_control_periods_between_samples(rate, control, every) -> None:  # noqa: ANN001
    """A stream at ``rate`` is every round(control/rate)-th period, at least every one; 0 Hz or less is none."""
    from baxter_dac.diagnostics import periods_per_sample

    assert periods_per_sample(rate, control) == every
