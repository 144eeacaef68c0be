"""Tests of the input monitors: /clock validity, jumps and resolution; starvation of the joint states."""

from __future__ import annotations

import math

import pytest

from baxter_dac.input_health import (
    JUMP_REPORT_S,
    NSEC_PER_S,
    RESOLUTION_WINDOW,
    ClockMonitor,
    ClockVerdict,
    StarvationMonitor,
)

DT = 0.01
TOL = 0.02


def _feed(mon: ClockMonitor, step: float, n: int, t0: float = 10.0) -> None:
    for i in range(n):
        t = t0 + i * step
        mon.judge(int(t), round((t - int(t)) * 1e9) % 1_000_000_000)


def test_negative_and_malformed_clock_samples_are_refused() -> None:
    """A negative sec and nanosec ≥ 1e9 are not usable; 0 s and the largest nanosec are."""
    m = ClockMonitor(DT, TOL)
    assert m.judge(-1, 0).verdict is ClockVerdict.NEGATIVE and not m.judge(-1, 0).usable
    assert m.judge(0, 1_000_000_000).verdict is ClockVerdict.MALFORMED
    assert m.judge(0, 0).usable and m.judge(0, 999_999_999).usable


def test_one_sample_jumps_are_reported_on_both_sides_of_the_threshold() -> None:
    """A step just above JUMP_REPORT_S is a forward jump, just below is not; any step back is reported."""
    m = ClockMonitor(DT, TOL)
    m.judge(100, 0)
    assert m.judge(100 + int(JUMP_REPORT_S), 1_000_000).verdict is ClockVerdict.JUMP_FORWARD
    m = ClockMonitor(DT, TOL)
    m.judge(100, 0)
    assert m.judge(100, int((JUMP_REPORT_S - 1e-3) * 1e9)).verdict is ClockVerdict.OK
    j = m.judge(95, 0)
    assert j.verdict is ClockVerdict.JUMP_BACK and j.usable and "jumped back by" in j.text


def test_a_coarse_clock_is_named_and_a_fine_one_is_not() -> None:
    """Median step just above max(tolerance, 2 dt) is coarse (the cause names the step); just below is not."""
    edge = max(TOL, 2 * DT)
    m = ClockMonitor(DT, TOL)
    _feed(m, edge * 1.05, RESOLUTION_WINDOW + 1)
    cause = m.coarse()
    assert cause is not None and "/clock advances in" in cause and f"{DT:g} s control period" in cause
    m = ClockMonitor(DT, TOL)
    _feed(m, edge * 0.95, RESOLUTION_WINDOW + 1)
    assert m.coarse() is None
    assert math.isnan(ClockMonitor(DT, TOL).resolution_s)


def test_a_10_hz_clock_is_coarse_for_100_hz_and_500_hz_states_are_not_for_1_khz() -> None:
    """The two real cases: /clock at 10 Hz under a 100 Hz loop; a 500 Hz sim under a 1 kHz loop."""
    m = ClockMonitor(0.01, TOL)
    _feed(m, 0.1, RESOLUTION_WINDOW + 1)
    assert "0.1 s steps" in (m.coarse() or "")
    m = ClockMonitor(0.001, TOL)
    _feed(m, 0.002, RESOLUTION_WINDOW + 1)
    assert m.coarse() is None


def test_starvation_needs_the_window_and_the_count() -> None:
    """Every state rejected: a cause after window_s with min_rejected states, not before; one accepted clears it."""
    s = StarvationMonitor(window_s=1.0, min_rejected=5)
    for i in range(5):
        s.rejected("velocity: missing for ['right_s0', 'right_s1'] …", 0.25 * i)
    assert s.cause(0.999) is None
    cause = s.cause(1.0)
    assert cause is not None and cause.startswith("every joint state rejected: velocity: missing")
    assert "5 states" in cause
    s.accepted()
    assert s.cause(5.0) is None
    few = StarvationMonitor(window_s=1.0, min_rejected=5)
    for i in range(4):
        few.rejected("x", 0.5 * i)
    assert few.cause(10.0) is None


def test_sim_clock_is_the_newer_of_both_clocks_and_refuses_a_negative_sample() -> None:
    """SimClock: the own reader's newest usable sample or rclpy's clock, whichever is newer; -5 s is refused."""
    from baxter_dac.input_health import ClockMonitor, ClockVerdict, SimClock

    c = SimClock(ClockMonitor(0.01, 0.02))
    assert c.now(3.0) == 3.0 and c.waiting_for_first(0.0) and not c.waiting_for_first(0.001)
    c.take(5, 0)
    assert c.now(3.0) == 5.0 and c.now(6.0) == 6.0 and not c.waiting_for_first(0.0)
    judged = c.take(-5, 0)
    assert judged.verdict is ClockVerdict.NEGATIVE and c.now(3.0) == 5.0


# ----- each judgement's record and the exact edges (mutation survivors) -----
def test_each_clock_judgement_carries_its_verdict_time_and_text() -> None:
    """Refusals: NaN time and the reason; OK: the time, no text; jumps: the time and both ends in the text."""
    m = ClockMonitor(0.01, 0.02)
    neg = m.judge(-5, 7)
    assert neg.verdict is ClockVerdict.NEGATIVE and math.isnan(neg.t_s) and not neg.usable
    assert neg.text == ("/clock sample with a negative time (-5 s, 7 ns) ignored (a second clock source, a replay, "
                        "a simulator restarting near 0?)")
    bad = m.judge(1, NSEC_PER_S)
    assert bad.verdict is ClockVerdict.MALFORMED and math.isnan(bad.t_s) and not bad.usable
    assert bad.text == "/clock sample with nanosec = 1000000000 (expected 0..999999999) ignored"
    ok = m.judge(10, 500_000_000)
    assert (ok.verdict, ok.t_s, ok.text, ok.usable) == (ClockVerdict.OK, 10.5, "", True)
    fwd = m.judge(12, 0)
    assert (fwd.verdict, fwd.t_s) == (ClockVerdict.JUMP_FORWARD, 12.0) and fwd.usable
    assert fwd.text == "/clock jumped forward by 1.500 s (from 10.500 s to 12.000 s)"
    back = m.judge(11, 0)
    assert (back.verdict, back.t_s) == (ClockVerdict.JUMP_BACK, 11.0) and back.usable
    assert back.text == "/clock jumped back by 1.000 s (from 12.000 s to 11.000 s)"
    same = m.judge(11, 0)
    assert (same.verdict, same.t_s) == (ClockVerdict.OK, 11.0)
    step = m.judge(11, 10_000_000)
    assert (step.verdict, step.t_s, step.text) == (ClockVerdict.OK, 11.01, "")


def test_a_forward_step_of_exactly_the_report_threshold_is_not_a_jump() -> None:
    """A step of exactly JUMP_REPORT_S is the clock running (OK); the resolution counts it."""
    m = ClockMonitor(0.01, 0.02)
    m.judge(10, 0)
    assert m.judge(10 + int(JUMP_REPORT_S), 0).verdict is ClockVerdict.OK


def test_the_resolution_window_keeps_only_the_last_steps() -> None:
    """After coarse steps, RESOLUTION_WINDOW fine ones make the clock fine again (old steps forgotten)."""
    m = ClockMonitor(0.01, 0.02)
    t = 0
    for _ in range(RESOLUTION_WINDOW + 1):  # the first sample makes no step: RESOLUTION_WINDOW coarse steps
        t += 100_000_000  # 0.1 s steps: coarse
        m.judge(*divmod(t, NSEC_PER_S))
    assert m.coarse() is not None
    for _ in range(RESOLUTION_WINDOW):
        t += 10_000_000  # 10 ms steps
        m.judge(*divmod(t, NSEC_PER_S))
    assert m.coarse() is None and m.resolution_s == pytest.approx(0.01)


def test_a_clock_exactly_as_coarse_as_allowed_is_fine() -> None:
    """A median step exactly max(future_tolerance_s, 2 dt) is not coarse; the text says what to do otherwise."""
    m = ClockMonitor(0.25, 0.5)  # 2 dt = 0.5 = tolerance (exact in binary)
    for k in range(RESOLUTION_WINDOW + 1):
        m.judge(k // 2, 500_000_000 * (k % 2))
    assert m.resolution_s == 0.5 and m.coarse() is None
    m2 = ClockMonitor(0.25, 0.5)
    for k in range(RESOLUTION_WINDOW + 1):
        m2.judge(k, 0)
    assert m2.coarse().endswith("publish /clock at the control rate, or run without use_sim_time")


def test_starvation_counts_its_window_from_the_first_rejection_and_restarts_at_zero() -> None:
    """StarvationMonitor: rejections from t = 100 s: no cause at 100.5 s, a cause at 101 s naming 1 s; accepted: count from 0."""
    s = StarvationMonitor(window_s=1.0, min_rejected=5)
    for i in range(5):
        s.rejected("stamp: older than the last", 100.0 + 0.1 * i)
    assert s.cause(100.5) is None
    assert s.cause(101.0) == ("every joint state rejected: stamp: older than the last (5 states in 1 s, "
                              "none accepted)")
    s.accepted()
    for i in range(4):  # one fewer than min_rejected after the accepted state
        s.rejected("x", 200.0 + 0.1 * i)
    assert s.cause(300.0) is None
    s.rejected("x", 200.5)
    assert s.cause(300.0) == "every joint state rejected: x (5 states in 100 s, none accepted)"
