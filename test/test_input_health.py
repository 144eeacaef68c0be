"""Tests of the input monitors: /clock validity, jumps and resolution; starvation of the joint states."""

from __future__ import annotations

import math

from baxter_dac.input_health import (
    JUMP_REPORT_S,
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
