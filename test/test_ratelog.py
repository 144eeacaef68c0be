"""Tests of baxter_model.ratelog: rejections and repeating log lines are throttled, never lost."""

from __future__ import annotations

from baxter_model.ratelog import MAX_KINDS, LineThrottle, RejectLog, line_kind

RESTART = "joint states restart at stamp {:.3f} s (last was {:.3f} s): treated as a new robot session"


def test_a_rejection_is_reported_at_once_and_the_rest_once_a_period_with_their_count() -> None:
    """First rejection: its line; within the period: None; at the period: the count and the last reason."""
    log = RejectLog(1.0)
    assert log.reject("/s", "nan", 0.0, "position: NaN") == "rejected /s: position: NaN"
    assert log.reject("/s", "nan", 0.5) is None
    assert log.reject("/s", "old", 0.999, "stamp older") is None
    assert log.reject("/s", "old", 1.0) == "rejected 3 message(s) on /s in the last 1 s; last: old"
    assert log.flush(1.5) == []
    log.reject("/s", "nan", 1.2)
    assert log.flush(1.9) == [] and log.flush(2.0) == ["rejected 1 message(s) on /s in the last 1 s; last: nan"]
    assert log.total("/s") == 5 and log.total("/other") == 0 and log.counts[("/s", "old")] == 2


def test_line_kind_takes_out_every_number() -> None:
    """Integers, decimals, signs and exponents become '#'; the words stay."""
    assert line_kind("joint 2 moves at -1.71 rad/s (> 1.50), 3e-05 s, .5") == "joint # moves at # rad/s (> #), # s, #"
    assert line_kind(RESTART.format(1.0, 2.0)) == line_kind(RESTART.format(123.456, 0.001))


def test_line_kind_takes_out_what_is_quoted() -> None:
    """Quoted names (what a message brought) do not make a template of their own; the words around them stay."""
    a = "goal rejected: unknown joints ['x1ab', \"zz\"] (expected 7)"
    b = "goal rejected: unknown joints ['q', \"yy9\"] (expected 7)"
    assert line_kind(a) == line_kind(b) == "goal rejected: unknown joints ['…', '…'] (expected #)"


def test_lines_of_one_kind_beyond_the_burst_are_held_and_summarised_before_the_next() -> None:
    """3 lines of a kind pass in a window; the 4th to 10th are held; the next window starts with their count."""
    th = LineThrottle(1.0, 3)
    passed = [th.admit("warning", RESTART.format(t, t - 0.1), t) for t in (0.0, 0.1, 0.2)]
    assert passed == [[("warning", RESTART.format(t, t - 0.1))] for t in (0.0, 0.1, 0.2)]
    for k in range(7):
        assert th.admit("warning", RESTART.format(0.3 + k * 0.1, 0.2), 0.3 + k * 0.09) == []
    last = RESTART.format(0.9, 0.2)
    out = th.admit("warning", RESTART.format(1.5, 1.4), 1.0)
    assert out == [("warning", f"7 more line(s) like this in the last 1 s, the last: {last}"),
                   ("warning", RESTART.format(1.5, 1.4))]


def test_another_kind_is_never_held_behind_a_repeating_one() -> None:
    """A HOLD line passes while the restart lines are held."""
    th = LineThrottle(1.0, 1)
    th.admit("warning", RESTART.format(0.0, 0.0), 0.0)
    assert th.admit("warning", RESTART.format(0.1, 0.0), 0.1) == []
    assert th.admit("error", "HOLD: joint 2 moves at 1.71 rad/s", 0.2) == [("error", "HOLD: joint 2 moves at 1.71 rad/s")]


def test_flush_summarises_held_lines_once_their_window_has_passed() -> None:
    """Just before the window's end: nothing; at it: one summary with the last held line's level; then nothing."""
    th = LineThrottle(0.5, 1)
    th.admit("info", "goal 1 accepted", 0.0)
    th.admit("info", "goal 2 accepted", 0.1)
    th.admit("warning", "goal 3 accepted", 0.2)
    assert th.flush(0.499) == []
    assert th.flush(0.5) == [("warning", "2 more line(s) like this in the last 0.5 s, the last: goal 3 accepted")]
    assert th.flush(5.0) == []
    assert th.admit("info", "goal 4 accepted", 0.6) == [("info", "goal 4 accepted")]  # flush began a new window


def test_a_clock_that_goes_back_starts_a_new_window() -> None:
    """A time before the window's start lets the line through with the held count (no window frozen ahead)."""
    th = LineThrottle(1.0, 1)
    th.admit("info", "x 1", 10.0)
    th.admit("info", "x 2", 10.5)
    assert th.admit("info", "x 3", 2.0) == [("info", "1 more line(s) like this in the last 1 s, the last: x 2"),
                                            ("info", "x 3")]


def test_admit_all_keeps_the_order_and_the_kinds_are_bounded() -> None:
    """admit_all is admit in order; beyond MAX_KINDS kinds, those holding nothing are forgotten, held ones kept."""
    th = LineThrottle(1.0, 1)
    assert th.admit_all([("info", "a 1"), ("info", "b"), ("info", "a 2")], 0.0) == [("info", "a 1"), ("info", "b")]
    for k in range(MAX_KINDS + 10):
        th.admit("info", f"name_{chr(97 + k % 26)}{chr(97 + k // 26 % 26)}", 0.0)
    assert len(th._kinds) <= MAX_KINDS
    assert th.flush(1.0) == [("info", "1 more line(s) like this in the last 1 s, the last: a 2")]
