"""Tests of baxter_dac.oscillation: the torque limit-cycle check, each threshold on both sides."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from baxter_dac.oscillation import OscillationMonitor
from baxter_dac.params import ALL_PARAMS
from baxter_model.errors import BaxterDacError, ConfigError
from baxter_model.joints import TORQUE_LIMITS

H = 15.0  # [N·m] the swing of every joint in these tests
WINDOW = 0.1  # [s]
N = 4  # swings that make an oscillation


def _run(mon: OscillationMonitor, values: list[float], dt: float, joint: int = 5, t0: float = 0.0) -> list:
    """Feed joint ``joint`` the values (others 0), one per ``dt``: the verdicts that were not None."""
    found = []
    for k, v in enumerate(values):
        tau = np.zeros(7)
        tau[joint] = v
        verdict = mon.observe(t0 + k * dt, tau)
        if verdict is not None:
            found.append((k, verdict))
    return found


def _square(amp: float, n: int) -> list[float]:
    """0, then +amp, -amp, ... (n values after the 0).

    With 2·amp >= the swing, the move at index 2 sets the direction and each one after it is a swing (the k-th at
    index k + 2).
    """
    return [0.0] + [amp if k % 2 == 0 else -amp for k in range(n)]


def test_n_swings_hold_and_n_minus_one_do_not() -> None:
    """±H/2 alternating: the first move of H sets the direction, each reversal after it is a swing; the N-th names it."""
    mon = OscillationMonitor(H, WINDOW, N)
    values = _square(H / 2, N + 2)  # 0 → +H/2 → -H/2 (direction only), then N reversals of H
    assert _run(mon, values[:-1], 0.01) == []  # N - 1 swings
    mon.reset()
    found = _run(mon, values, 0.01)
    assert [k for k, _ in found] == [N + 2]
    v = found[0][1]
    assert (v.joint, v.swings) == (5, N)
    assert v.span_s == pytest.approx((N - 1) * 0.01)
    assert v.text.startswith("joint 6 oscillates") and f"{N} times in 30 ms" in v.text and "15.0 N·m" in v.text


def test_a_first_swing_downwards_counts_as_one_upwards() -> None:
    """The square wave starting negative: the same count, the N-th swing at the same index (rises set direction)."""
    found = _run(OscillationMonitor(H, WINDOW, N), [-v for v in _square(H / 2, N + 2)], 0.01)
    assert [k for k, _ in found] == [N + 2]


def test_a_swing_exactly_window_s_old_has_left_the_window() -> None:
    """Binary-exact times: 2 swings exactly window_s apart are not both in it; a hair closer they are."""
    window = 0.25  # [s] exact in binary, as are the times below
    mon = OscillationMonitor(H, window, 2)
    assert _run(mon, _square(H / 2, 4), window) == []  # swings at 0.75 s and 1.0 s
    mon = OscillationMonitor(H, window, 2)
    assert _run(mon, _square(H / 2, 4), window - 2.0**-20)


def test_a_monotonic_run_of_many_swings_is_no_swing() -> None:
    """A torque that only rises (4·H in 10 ms) or only falls reverses nothing: no swing even with N = 2."""
    ramp = list(np.linspace(0.0, 4 * H, 11))
    assert _run(OscillationMonitor(H, WINDOW, 2), ramp, 0.001) == []
    assert _run(OscillationMonitor(H, WINDOW, 2), [-v for v in ramp], 0.001) == []


def test_the_trough_is_the_lowest_value_since_the_reversal() -> None:
    """Ramps down past the reversal point and back up: the rise is measured from the true trough, not the turn."""
    # +H, then down by H (the turn, at 0) and on to -H/2 in steps, then up to +H/2: a rise of H from the trough
    # (from the turn it is H/2 only, no swing)
    tri = [0.0, H, H / 2, 0.0, -H / 2, 0.0, H / 2]
    found = _run(OscillationMonitor(H, WINDOW, 2), tri * 1, 0.01)
    assert [k for k, _ in found] == [6]


def test_a_reversal_just_below_the_swing_is_not_counted() -> None:
    """Reversals of H·(1 - 1e-9) never count; reversals of exactly H do (the threshold is inclusive)."""
    below = OscillationMonitor(H, WINDOW, N)
    assert _run(below, _square(H / 2 * (1 - 1e-9), 20), 0.01) == []
    at = OscillationMonitor(H, WINDOW, N)
    assert _run(at, _square(H / 2, 20), 0.01)


def test_the_window_on_both_sides() -> None:
    """N swings spanning just under the window hold; spaced so the first has left it when the N-th comes, not."""
    span_in = WINDOW * (1 - 1e-6)  # first to N-th swing
    mon = OscillationMonitor(H, WINDOW, N)
    assert _run(mon, _square(H / 2, N + 2), span_in / (N - 1))
    mon = OscillationMonitor(H, WINDOW, N)
    assert _run(mon, _square(H / 2, 40), WINDOW * (1 + 1e-6) / (N - 1)) == []  # each has left when the N-th comes


def test_the_count_does_not_depend_on_the_control_rate() -> None:
    """A 40 Hz ±H cycle is found at 100 Hz and at 1 kHz within the window; a slower one at 4 Hz is not."""
    for rate in (100.0, 1000.0):
        t = np.arange(0.0, 0.5, 1.0 / rate)
        fast = OscillationMonitor(H, WINDOW, N)
        hits = _run(fast, list(H * np.sin(2 * np.pi * 40.0 * t + 0.3)), 1.0 / rate)
        assert hits and hits[0][0] / rate < WINDOW, rate
        slow = OscillationMonitor(H, WINDOW, N)
        assert _run(slow, list(H * np.sin(2 * np.pi * 4.0 * t)), 1.0 / rate) == [], rate


def test_tracking_torques_that_reverse_once_are_no_oscillation() -> None:
    """A full-limit move there and back (one reversal) and a slow drift over the whole range: nothing."""
    mon = OscillationMonitor(H, WINDOW, N)
    there_back = list(np.concatenate([np.linspace(-H, H, 30), np.linspace(H, -H, 30)]))
    assert _run(mon, there_back * 1, 0.01) == []
    assert _run(OscillationMonitor(H, WINDOW, 2), there_back, 0.01) == []  # one swing only, even for N = 2


def test_each_joint_is_judged_against_its_own_swing() -> None:
    """Per-joint swings: the shoulder's 50 N·m is not reached by ±20 N·m, the wrist's 15 N·m is."""
    swing = TORQUE_LIMITS.copy()  # [50]*4 + [15]*3
    assert _run(OscillationMonitor(swing, WINDOW, N), _square(20.0, 10), 0.01, joint=1) == []
    hits = _run(OscillationMonitor(swing, WINDOW, N), _square(20.0, 10), 0.01, joint=6)
    assert hits and hits[0][1].joint == 6


def test_the_joint_with_the_most_swings_is_named() -> None:
    """Two joints oscillating: the one with more swings in the window is named (lowest index on a tie)."""
    mon = OscillationMonitor(H, WINDOW, N)
    found = None
    for k in range(12):
        tau = np.zeros(7)
        s = 1.0 if k % 2 == 0 else -1.0
        tau[2] = s * H if k >= 1 else 0.0  # joint 3 starts one period earlier: more swings
        tau[4] = s * H if k >= 3 else 0.0
        found = found or mon.observe(k * 0.01, tau)
    assert found is not None and found.joint == 2
    tie = OscillationMonitor(H, WINDOW, N)
    found = None
    for k in range(12):
        tau = np.zeros(7)
        tau[[3, 5]] = (H if k % 2 == 0 else -H) if k else 0.0
        found = found or tie.observe(k * 0.01, tau)
    assert found is not None and found.joint == 3


def test_reset_forgets_the_history_and_off_never_holds() -> None:
    """After reset the count starts over; swings = 0 is off."""
    mon = OscillationMonitor(H, WINDOW, N)
    values = _square(H / 2, N + 1)  # N - 1 swings
    assert _run(mon, values, 0.01) == []
    mon.reset()
    assert _run(mon, [values[-1] * -1.0], 0.01, t0=1.0) == []  # would have been the N-th swing
    assert OscillationMonitor(0.5, WINDOW, N).swing_nm.tolist() == [0.5] * 7  # any swing > 0 is a setting
    off = OscillationMonitor(H, WINDOW, 0)
    assert not off.enabled and _run(off, _square(H, 50), 0.01) == []


@pytest.mark.parametrize(("args", "match"), [
    ((0.0, WINDOW, N), "swing_nm: expected 7 values > 0"),
    (([H] * 6, WINDOW, N), "^swing_nm: expected 7 values"),
    ((H, 0.0, N), "window_s: expected a finite value > 0"),
    ((H, float("nan"), N), "window_s"),
    ((H, WINDOW, 1), "swings: expected 0 .off. or an integer >= 2, got 1"),
    ((H, WINDOW, -1), "swings"),
    ((H, WINDOW, 2.5), "swings"),
])
def test_settings_are_refused_with_the_field_named(args: tuple, match: str) -> None:
    """Non-positive swing or window, 6 values, 1, negative or fractional swings: a typed error naming the field."""
    with pytest.raises(BaxterDacError, match=match):
        OscillationMonitor(*args)
    assert issubclass(ConfigError, BaxterDacError)


@settings(max_examples=30, deadline=None)
@given(amp=st.floats(0.05, 2.0), n_swings=st.integers(2, 8), period=st.floats(0.002, 0.02))
def test_holds_iff_n_swings_of_at_least_the_threshold_fall_in_the_window(amp: float, n_swings: int,
                                                                          period: float) -> None:
    """A square wave of peak-to-peak amp·H: held iff amp >= 1 and N reversals fit within the window."""
    assume(abs(amp - 1.0) > 1e-9 and abs(amp - 2.0) > 1e-9
           and abs((n_swings - 1) * period - WINDOW) > 1e-9)  # not within rounding of an edge
    mon = OscillationMonitor(H, WINDOW, n_swings)
    hits = _run(mon, _square(amp * H / 2, 30), period)
    expected = amp >= 1.0 and (n_swings - 1) * period < WINDOW
    assert bool(hits) == expected, (amp, n_swings, period, hits[:1])
    if hits:
        first = 1 if amp >= 2.0 else 2  # the move that sets the direction: 0 → +amp·H/2 already, or the next one
        assert hits[0][0] == n_swings + first  # at the N-th swing after it, not before


def _recorded_chatter() -> tuple[np.ndarray, np.ndarray]:
    """test/data/w1_chatter.csv: t [s] (n,), tau [N·m] (n, 7)."""
    data = np.loadtxt(Path(__file__).with_name("data") / "w1_chatter.csv", delimiter=",", comments="#", skiprows=4)
    return data[:, 0], data[:, 1:]


def test_the_recorded_w1_limit_cycle_is_held_and_the_tracking_before_it_is_not() -> None:
    """The real-time run's W1 chatter: named at the default settings within 0.1 s of its onset; nothing before it."""
    t, tau = _recorded_chatter()
    spec = {k: ALL_PARAMS[f"supervisor.oscillation_{k}"].default for k in ("swings", "window_s", "swing_fraction")}
    mon = OscillationMonitor(spec["swing_fraction"] * TORQUE_LIMITS, spec["window_s"], spec["swings"])
    found = next(((tk, v) for tk, row in zip(t, tau, strict=True) if (v := mon.observe(tk, row)) is not None), None)
    assert found is not None
    onset = t[1:][np.abs(np.diff(tau[:, 5])) > 10.0][0]  # [s] W1's first step of more than 10 N·m
    assert found[1].joint == 5 and onset <= found[0] <= onset + spec["window_s"], (onset, found)
