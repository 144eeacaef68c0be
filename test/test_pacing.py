"""Tests of baxter_dac.pacing: when a period runs in timer mode, and the time of an on-state period."""

from __future__ import annotations

import math

import pytest

from baxter_dac.pacing import (
    ON_STATE_CLOCK_LAG_PERIODS,
    ON_STATE_MAX_STEP_PERIODS,
    STATE_STEP_SPACING,
    STEP_TOKENS_MAX,
    TICK_DEFER_PERIODS,
    StatePacer,
    on_state_time,
)

DT = 0.01


def test_a_state_is_stepped_on_arrival_only_with_a_token_and_half_a_period_after_the_last() -> None:
    """Step on arrival needs a token and STATE_STEP_SPACING periods since the last period; just inside/outside."""
    p = StatePacer(DT, 0.0)
    assert p.step_on_arrival(0.0)
    p.ran(0.0, stepped=True)
    spacing = STATE_STEP_SPACING * DT
    assert not p.step_on_arrival(spacing * 0.99)  # too soon (and no whole token yet)
    p2 = StatePacer(DT, 0.0)
    p2.ran(0.0, stepped=False)  # a tick that stepped nothing spends no token
    assert not p2.step_on_arrival(spacing * 0.99)
    assert p2.step_on_arrival(spacing * 1.01)


def test_tokens_fill_at_the_control_rate_and_are_capped() -> None:
    """One token per period, at most STEP_TOKENS_MAX: a burst after a long pause steps at most that many."""
    p = StatePacer(DT, 0.0)
    assert p.tokens(100 * DT) == pytest.approx(STEP_TOKENS_MAX)
    p.ran(100 * DT, stepped=True)
    assert p.tokens(100 * DT) == pytest.approx(STEP_TOKENS_MAX - 1.0)
    assert p.tokens(100.5 * DT) == pytest.approx(STEP_TOKENS_MAX - 0.5)


def test_a_faster_state_stream_is_stepped_at_the_control_rate_on_average() -> None:
    """States at 4× the control rate for 1 s: the steps are the control rate's within one token."""
    p = StatePacer(DT, 0.0)
    steps = 0
    for k in range(400):
        t = k * DT / 4
        if p.step_on_arrival(t):
            p.ran(t, stepped=True)
            steps += 1
    assert abs(steps - 100) <= math.ceil(STEP_TOKENS_MAX)


def test_the_tick_runs_the_period_only_when_no_state_was_stepped_lately() -> None:
    """tick_due is False within TICK_DEFER_PERIODS of the last step and True just after."""
    p = StatePacer(DT, 0.0)
    assert p.tick_due(0.0)
    p.ran(1.0, stepped=True)
    defer = TICK_DEFER_PERIODS * DT
    assert not p.tick_due(1.0 + defer * 0.99)
    assert p.tick_due(1.0 + defer * 1.01)
    p.ran(2.0, stepped=False)  # a tick that held: the next tick one spacing later at the earliest
    assert not p.tick_due(2.0 + STATE_STEP_SPACING * DT * 0.99)
    assert p.tick_due(2.0 + STATE_STEP_SPACING * DT * 1.01)


def test_an_on_state_period_runs_at_the_stamp_of_a_plausible_next_state() -> None:
    """The next state (within ON_STATE_MAX_STEP_PERIODS) runs at its stamp, even ahead of a trailing /clock."""
    assert on_state_time(1.01, 1.0, 1.0, 1.0, DT, 0.02) == pytest.approx(1.01)
    ahead = 1.0 + ON_STATE_MAX_STEP_PERIODS * DT
    assert on_state_time(ahead * 0.999 + 0.001, 0.99, 1.0, 0.99, DT, 0.02) == pytest.approx(ahead * 0.999 + 0.001)
    assert on_state_time(1.0 + 1.01 * ON_STATE_MAX_STEP_PERIODS * DT, 1.0, 1.0, 1.0, DT, 0.02) == 1.0  # too far
    assert on_state_time(5.0, 5.0 - 1.01 * ON_STATE_CLOCK_LAG_PERIODS * DT, -math.inf, 0.0, DT, 0.02) \
        == pytest.approx(5.0 - 1.01 * ON_STATE_CLOCK_LAG_PERIODS * DT)  # first state, beyond the lag: the clock


def test_an_on_state_time_earlier_than_the_last_period_within_the_lag_is_that_period() -> None:
    """A clock trailing the last period within the lag gives the last period's time; beyond it, a restart's."""
    lag = ON_STATE_CLOCK_LAG_PERIODS * DT
    assert on_state_time(0.5, 2.0 - 0.99 * lag, 1.0, 2.0, DT, 0.02) == 2.0  # stale state, clock slightly back
    back = 2.0 - 1.01 * lag
    assert on_state_time(0.5, back, 1.0, 2.0, DT, 0.02) == pytest.approx(back)


# ----- exact edges (each threshold is inclusive where the module says "at least"/"at most") -----
DTX = 0.25  # [s] a period whose multiples by 0.5, 1.5 and 5 are exact in binary


def test_a_new_pacer_has_exactly_one_token() -> None:
    """At t0 one state may be stepped; a second one at t0 + half a period is not (no second token yet)."""
    p = StatePacer(DTX, 0.0)
    assert p.step_on_arrival(0.0)
    p.ran(0.0, True)
    assert not p.step_on_arrival(STATE_STEP_SPACING * DTX)  # 0.5 tokens


def test_the_step_spacing_and_the_tick_deferral_are_inclusive() -> None:
    """Exactly STATE_STEP_SPACING periods after the last period a state steps; after TICK_DEFER_PERIODS the tick runs."""
    p = StatePacer(DTX, -10.0)  # a full bucket
    p.ran(0.0, True)
    assert p.step_on_arrival(STATE_STEP_SPACING * DTX)
    assert not p.step_on_arrival(STATE_STEP_SPACING * DTX - 1e-9)
    assert p.tick_due(TICK_DEFER_PERIODS * DTX)
    assert not p.tick_due(TICK_DEFER_PERIODS * DTX - 1e-9)
    q = StatePacer(DTX, -10.0)
    q.ran(0.0, True)
    q.ran(1.0 * DTX, False)  # a tick ran a period without a state: the spacing counts from it
    assert not q.tick_due(1.0 * DTX + STATE_STEP_SPACING * DTX - 1e-9)
    assert q.tick_due(1.0 * DTX + STATE_STEP_SPACING * DTX)


def test_on_state_edges_are_inclusive() -> None:
    """At exactly the clock lag ahead or ON_STATE_MAX_STEP_PERIODS after the last a state runs at its stamp."""
    lag = ON_STATE_CLOCK_LAG_PERIODS * DTX
    assert on_state_time(lag, 0.0, -math.inf, -math.inf, DTX, 0.0) == lag
    assert on_state_time(10.0 + ON_STATE_MAX_STEP_PERIODS * DTX, 10.0, 10.0, 10.0, DTX, 0.0) == \
        10.0 + ON_STATE_MAX_STEP_PERIODS * DTX
    assert on_state_time(10.0, 9.0, 10.0, -math.inf, DTX, 0.0) == 9.0  # not newer than the last: the clock's
    assert on_state_time(-1.0, 100.0 - lag, 5.0, 100.0, DTX, 0.0) == 100.0 - lag  # a restart: its own time
    assert on_state_time(-1.0, 100.0 - lag + DTX, 5.0, 100.0, DTX, 0.0) == 100.0  # within the lag: that period
    assert on_state_time(-1.0, 100.0, 5.0, 100.0, DTX, 0.0) == 100.0  # the same time: unchanged
