"""Tests of baxter_dac.trajectory_inbox: receipt checks, worker validation, repeats, the newest waiting."""

from __future__ import annotations

import json
import threading
import time

import pytest

from baxter_dac.trajectory_inbox import Outcome, Receipt, TrajectoryInbox
from baxter_model.errors import TrajectoryError


def _count(data: bytes) -> int:
    try:
        return len(json.loads(data)["points"])
    except (ValueError, KeyError) as exc:
        raise TrajectoryError(f"malformed: {exc}") from exc


def _convert(msg: dict) -> tuple:
    if any(p < 0 for p in msg["points"]):
        raise TrajectoryError("points: expected non-negative")
    return tuple(msg["points"])


def _inbox(limit: int = 3, gate: threading.Event | None = None) -> TrajectoryInbox:
    def decode(data: bytes) -> dict:
        if gate is not None:
            gate.wait(5.0)
        return json.loads(data)
    return TrajectoryInbox(limit, _count, decode, _convert)


def _wait(inbox: TrajectoryInbox) -> object:
    t0 = time.monotonic()
    while not inbox.ready and time.monotonic() - t0 < 5.0:
        time.sleep(0.001)
    return inbox.poll()


def _msg(*points: int, tag: str = "") -> bytes:
    return json.dumps({"points": list(points), "tag": tag}).encode()


def test_the_point_limit_is_checked_on_receipt_on_both_sides() -> None:
    """Limit points are validated; limit + 1 are refused on receipt with the count and the parameter named."""
    inbox = _inbox(limit=3)
    assert inbox.offer(_msg(1, 2, 3)).receipt is Receipt.VALIDATING
    res = _wait(inbox)
    assert res.outcome is Outcome.VALID and res.trajectory == (1, 2, 3)
    got = inbox.offer(_msg(1, 2, 3, 4))
    assert got.receipt is Receipt.TOO_MANY_POINTS and got.receipt.refused
    assert "4 points" in got.text and "max_trajectory_points = 3" in got.text
    inbox.close()


def test_malformed_bytes_are_refused_on_receipt_and_their_repeat_ignored() -> None:
    """Bytes without a point count are MALFORMED; the same bytes again are a REPEAT (logged once)."""
    inbox = _inbox()
    assert inbox.offer(b"{").receipt is Receipt.MALFORMED
    assert inbox.offer(b"{").receipt is Receipt.REPEAT
    inbox.close()


def test_an_invalid_trajectory_is_reported_with_the_reason_and_the_next_one_still_validates() -> None:
    """A conversion error gives INVALID with its text; the inbox keeps working."""
    inbox = _inbox()
    inbox.offer(_msg(1, -2))
    res = _wait(inbox)
    assert res.outcome is Outcome.INVALID and "non-negative" in res.error
    inbox.offer(_msg(1, 2))
    assert _wait(inbox).outcome is Outcome.VALID
    inbox.close()


def test_a_repeat_by_bytes_or_by_content_is_not_handled_again_but_an_earlier_message_is() -> None:
    """The same bytes: REPEAT on receipt; equal content in other bytes: SAME_AS_LAST; an older message: anew."""
    inbox = _inbox()
    a, b = _msg(1, 2), _msg(3)
    inbox.offer(a)
    assert _wait(inbox).outcome is Outcome.VALID
    assert inbox.offer(a).receipt is Receipt.REPEAT
    inbox.offer(a.replace(b", ", b",  "))  # the same content, other bytes
    assert _wait(inbox).outcome is Outcome.SAME_AS_LAST
    inbox.offer(b)
    assert _wait(inbox).trajectory == (3,)
    inbox.offer(a)
    assert _wait(inbox).trajectory == (1, 2)
    inbox.close()


def test_while_one_is_validated_only_the_newest_waits() -> None:
    """Three messages during a slow validation: the first and the last are validated, the middle one dropped."""
    gate = threading.Event()
    inbox = _inbox(gate=gate)
    assert inbox.offer(_msg(1)).receipt is Receipt.VALIDATING
    assert inbox.offer(_msg(2)).receipt is Receipt.WAITING
    assert inbox.offer(_msg(3)).receipt is Receipt.WAITING
    assert inbox.poll() is None  # nothing finished: the control loop does not wait
    gate.set()
    assert _wait(inbox).trajectory == (1,)
    assert _wait(inbox).trajectory == (3,)
    assert inbox.poll() is None
    inbox.close()


def test_bytes_that_do_not_decode_are_invalid_not_fatal() -> None:
    """A decoder that raises gives INVALID with a TrajectoryError text."""
    inbox = TrajectoryInbox(10, lambda _d: 1, lambda _d: (_ for _ in ()).throw(ValueError("bad CDR")), _convert)
    inbox.offer(b"x")
    res = _wait(inbox)
    assert res.outcome is Outcome.INVALID and "bad CDR" in res.error
    inbox.close()


@pytest.mark.parametrize("limit", [0, 1])
def test_a_limit_of_n_refuses_n_plus_one(limit: int) -> None:
    """The limit is inclusive for any value."""
    inbox = _inbox(limit=limit)
    assert inbox.offer(_msg(*range(limit))).receipt is Receipt.VALIDATING
    assert inbox.offer(_msg(*range(limit + 1))).receipt is Receipt.TOO_MANY_POINTS
    inbox.close()


def test_a_resend_of_the_running_trajectory_after_a_rejected_one_is_not_run_again() -> None:
    """Valid A, invalid B, then A again: A is SAME_AS_LAST (the last one that validated), not a restart."""
    inbox = _inbox()
    a = _msg(1, 2)
    inbox.offer(a)
    assert _wait(inbox).outcome is Outcome.VALID
    inbox.offer(_msg(-1))
    assert _wait(inbox).outcome is Outcome.INVALID
    inbox.offer(a)
    assert _wait(inbox).outcome is Outcome.SAME_AS_LAST
    inbox.close()


# ----- each result's record (mutation survivors) -----
def test_each_result_carries_its_outcome_message_and_reason() -> None:
    """MALFORMED names its error, and a resend is a REPEAT; INVALID and SAME_AS_LAST keep the decoded message."""
    inbox = _inbox()
    bad = b"{not json"
    got = inbox.offer(bad)
    assert got.receipt is Receipt.MALFORMED and got.text.startswith("malformed: ")
    assert inbox.offer(bad).receipt is Receipt.REPEAT
    assert inbox.offer(_msg(-1)).receipt is Receipt.VALIDATING
    res = _wait(inbox)
    assert (res.outcome, res.msg, res.trajectory, res.error) == (Outcome.INVALID, json.loads(_msg(-1)), None,
                                                                  "points: expected non-negative")
    assert inbox.offer(_msg(1, 2)).receipt is Receipt.VALIDATING
    res = _wait(inbox)
    assert (res.outcome, res.trajectory) == (Outcome.VALID, (1, 2))
    assert inbox.offer(_msg(1, 2) + b" ").receipt is Receipt.VALIDATING  # other bytes, same content
    res = _wait(inbox)
    assert (res.outcome, res.msg) == (Outcome.SAME_AS_LAST, json.loads(_msg(1, 2)))


def test_a_decoder_crash_is_an_invalid_result_with_the_crash_named() -> None:
    """An exception that is not a BaxterDacError (a converter bug, a KeyError) is INVALID with its text."""
    inbox = TrajectoryInbox(3, _count, json.loads, lambda msg: msg["missing"])
    inbox.offer(_msg(1))
    res = _wait(inbox)
    assert res.outcome is Outcome.INVALID and res.msg == json.loads(_msg(1)) and res.error == "'missing'"


# ----- the worker, its shutdown and the receipt of an oversized repeat (issue 21, mutation survivors) -----
def test_an_oversized_message_sent_again_is_a_repeat_not_a_second_refusal() -> None:
    """offer: the same too-long bytes twice: TOO_MANY_POINTS, then REPEAT (so the shell logs the refusal once)."""
    inbox = _inbox(limit=2)
    assert inbox.offer(_msg(1, 2, 3)).receipt is Receipt.TOO_MANY_POINTS
    assert inbox.offer(_msg(1, 2, 3)).receipt is Receipt.REPEAT
    inbox.close()


def test_validation_runs_on_one_named_worker_thread_in_the_order_of_submission() -> None:
    """One worker named traj…: a trajectory offered while an action goal's job runs waits for it, off the caller's thread."""
    seen, release, started = [], threading.Event(), threading.Event()

    def convert(msg: dict) -> tuple:
        seen.append(threading.current_thread().name)
        started.set()
        return tuple(msg["points"])

    inbox = TrajectoryInbox(3, _count, json.loads, convert)
    goal = inbox.submit(release.wait, 5.0)
    assert inbox.offer(_msg(1)).receipt is Receipt.VALIDATING
    assert not started.wait(0.1)  # a second worker, if there were one, would validate meanwhile
    assert not inbox.ready and seen == []
    release.set()
    assert goal.result(5.0) is True
    res = _wait(inbox)
    assert res is not None and res.outcome is Outcome.VALID
    assert len(seen) == 1 and seen[0].startswith("traj_") and seen[0] != threading.current_thread().name
    assert inbox.submit(pow, 2, 5).result(5.0) == 32  # the job's arguments reach it
    inbox.close()


def test_close_returns_while_a_validation_runs_and_cancels_the_jobs_not_started() -> None:
    """close: returns with a validation still blocked (no wait) and cancels a queued job (cancel_futures)."""
    release, running = threading.Event(), threading.Event()

    def decode(data: bytes) -> dict:
        running.set()
        release.wait(60.0)  # longer than the join below: a close that waited would still be waiting
        return json.loads(data)

    inbox = TrajectoryInbox(3, _count, decode, _convert)
    assert inbox.offer(_msg(1)).receipt is Receipt.VALIDATING
    assert running.wait(5.0)  # the validation has started: close cannot cancel it, only wait for it or not
    queued = inbox.submit(lambda: "ran")
    closer = threading.Thread(target=inbox.close)
    closer.start()
    closer.join(5.0)
    still_running = closer.is_alive()
    release.set()
    closer.join(5.0)
    assert not still_running
    assert queued.cancelled()
