"""Tests of baxter_dac.recording.losses: the recorder's loss accounting (sequence gaps, failed writes)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from baxter_dac.recording.losses import LossAccount, SequenceGaps


def test_sequence_gaps_count_missing_messages_of_a_single_writer() -> None:
    """A jump in a sole writer's sequence numbers counts the messages skipped; a restart or another writer does not."""
    gaps = SequenceGaps()
    for seq in (1, 2, 3, 7, 8, 10):  # 4-6 and 9 never arrived
        gaps.see("/a", seq, lambda _t: 1)
    gaps.see("/a", 1, lambda _t: 1)  # a new writer (a restarted node) starts again at 1
    gaps.see("/a", 2, lambda _t: 1)
    for seq in (1, 50, 2, 51):  # two writers interleaved: their jumps are not losses
        gaps.see("/b", seq, lambda _t: 2)
    gaps.see("/c", None, lambda _t: 1)  # a middleware without sequence numbers
    # a second writer that comes and goes: the step back to the first is no loss, even with one publisher left
    for seq, n in ((1000, 1), (1001, 1), (1, 2), (1002, 2), (2, 2), (1003, 1), (1004, 1), (1006, 1)):
        gaps.see("/d", seq, lambda _t, n=n: n)
    assert gaps.missing == {"/a": 4, "/d": 1}


def test_one_step_is_no_loss_and_two_steps_are_one() -> None:
    """Seq + 1: nothing missing; seq + 2: one; the count adds up over jumps of a sole writer."""
    gaps = SequenceGaps()
    gaps.see("/a", 5, lambda _t: 1)
    gaps.see("/a", 6, lambda _t: 1)
    assert gaps.missing == {} and gaps.last == {"/a": 6}
    gaps.see("/a", 8, lambda _t: 1)
    assert gaps.missing == {"/a": 1}
    gaps.see("/a", 12, lambda _t: 1)
    assert gaps.missing == {"/a": 4}


def test_a_jump_with_two_publishers_is_not_counted_and_publishers_are_asked_only_at_a_jump() -> None:
    """With 2 publishers a jump is no loss; the publisher count is asked at jumps only (not per message)."""
    asked: list[str] = []

    def publishers(topic: str) -> int:
        asked.append(topic)
        return 2

    gaps = SequenceGaps()
    for seq in (1, 2, 3, 4):
        gaps.see("/a", seq, publishers)
    assert asked == []
    gaps.see("/a", 9, publishers)
    assert asked == ["/a"] and gaps.missing == {}


def test_the_jump_after_a_switch_is_forgiven_once_then_counted() -> None:
    """A step back (another writer) forgives the next jump only; a second jump by the sole writer counts."""
    gaps = SequenceGaps()
    for seq in (10, 11, 3, 12):  # 3: another writer; 12: the switch back (forgiven)
        gaps.see("/a", seq, lambda _t: 1)
    assert gaps.missing == {}
    gaps.see("/a", 14, lambda _t: 1)  # now a loss of one
    assert gaps.missing == {"/a": 1}
    gaps.see("/a", 14, lambda _t: 1)  # a repeat is a switch too
    gaps.see("/a", 15, lambda _t: 1)  # a step of one ends it
    gaps.see("/a", 17, lambda _t: 1)
    assert gaps.missing == {"/a": 2}


def test_the_account_sums_gaps_and_failed_writes_and_names_only_topics_that_lost() -> None:
    """lost_by_topic = gaps + failed writes per topic, topics with 0 left out; the summary line says it all."""
    acc = LossAccount()
    for _ in range(3):
        acc.written("/js")
    acc.written("/cmd")
    acc.write_failed("/cmd")
    acc.write_failed("/cmd")
    for seq in (1, 2, 5):
        acc.gaps.see("/js", seq, lambda _t: 1)
    acc.gaps.see("/ok", 1, lambda _t: 1)
    acc.gaps.see("/ok", 2, lambda _t: 1)
    acc.write_failed("/one")  # exactly one lost: named too
    assert acc.lost_by_topic() == {"/js": 2, "/cmd": 2, "/one": 1}
    del acc.failed["/one"]
    assert acc.received == {"/js": 3, "/cmd": 1}
    assert acc.summary("/tmp/r.mcap") == ("wrote 4 messages to /tmp/r.mcap (/cmd 1, /js 3); "
                                         "lost 4 (/cmd 2, /js 2)")
    clean = LossAccount()
    clean.written("/js")
    assert clean.lost_by_topic() == {} and clean.summary("f.mcap") == "wrote 1 messages to f.mcap (/js 1); lost 0"


@settings(max_examples=30, deadline=None)
@given(steps=st.lists(st.integers(1, 5), min_size=1, max_size=40))
def test_a_sole_writer_loses_exactly_the_numbers_it_skipped(steps: list[int]) -> None:
    """Increasing sequence numbers of one writer: the missing count is the number of skipped values."""
    gaps = SequenceGaps()
    seq = 1
    gaps.see("/a", seq, lambda _t: 1)
    for s in steps:
        seq += s
        gaps.see("/a", seq, lambda _t: 1)
    assert gaps.missing.get("/a", 0) == sum(s - 1 for s in steps)
