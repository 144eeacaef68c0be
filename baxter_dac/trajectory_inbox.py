"""The controller's trajectory inbox: serialized trajectories in, validated ones out, off the control path.

A trajectory message may be huge or malformed. Its point count is read from the bytes on receipt
(refused above ``supervisor.max_trajectory_points``), then it is decoded and validated in a worker
thread; the control loop only polls for a finished result. A repeat of the last message handled (a
latched re-send to a late joiner) is recognised by its bytes; a re-send of the last message that validated
is recognised after decoding by its content (also after rejected ones in between), and ignored. Any other
message, an earlier one too, is handled anew. While one message is being validated
the newest that arrives waits; older waiting ones are dropped.

Pure: the decoding and validation functions are given (the ROS shell passes rclpy's deserializer and
the message converter), so every rule here is tested without DDS.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import enum
import hashlib
from collections.abc import Callable

from baxter_model.errors import BaxterDacError, TrajectoryError


class Receipt(enum.Enum):
    """What :meth:`TrajectoryInbox.offer` did with a message."""

    REPEAT = "repeat"  # the bytes of the last message handled: ignored
    MALFORMED = "malformed"
    TOO_MANY_POINTS = "too many points"
    VALIDATING = "validating"  # handed to the worker
    WAITING = "waiting"  # queued behind the one being validated

    @property
    def refused(self) -> bool:
        """Refused on receipt (logged by the caller)."""
        return self in (Receipt.MALFORMED, Receipt.TOO_MANY_POINTS)


class Outcome(enum.Enum):
    """The result of validating one message (:meth:`TrajectoryInbox.poll`)."""

    VALID = "valid"
    SAME_AS_LAST = "same as last"  # decoded equal to the last message handled: ignored
    INVALID = "invalid"


@dataclasses.dataclass(frozen=True)
class Receipted:
    """A receipt and, when refused, the line that says why."""

    receipt: Receipt
    text: str = ""


@dataclasses.dataclass(frozen=True)
class Validated:
    """A finished validation: the decoded message (None if it did not decode), the trajectory or the error."""

    outcome: Outcome
    msg: object = None
    trajectory: object = None
    error: str = ""


class TrajectoryInbox:
    """Receives serialized trajectories and validates them in one worker thread.

    Args:
        limit: most points a trajectory may have.
        count_points: the point count read from the bytes (raises TrajectoryError if malformed).
        decode: bytes to message.
        convert: message to the core trajectory (raises BaxterDacError naming the field).

    """

    def __init__(self, limit: int, count_points: Callable[[bytes], int], decode: Callable[[bytes], object],
                 convert: Callable[[object], object]) -> None:
        """An empty inbox with its worker."""
        self.limit = int(limit)
        self._count, self._decode, self._convert = count_points, decode, convert
        self._worker = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="traj")
        self._job: tuple[bytes, concurrent.futures.Future] | None = None
        self._next: tuple[bytes, bytes] | None = None
        self._last_digest: bytes | None = None
        self._last_msg: object = None

    def offer(self, data: bytes) -> Receipted:
        """A serialized message arrived (any thread that also polls)."""
        digest = hashlib.blake2b(data, digest_size=16).digest()
        if digest == self._last_digest:
            return Receipted(Receipt.REPEAT)
        try:
            n = self._count(data)
        except TrajectoryError as exc:
            self._last_digest = digest
            return Receipted(Receipt.MALFORMED, str(exc))
        if n > self.limit:
            self._last_digest = digest
            return Receipted(Receipt.TOO_MANY_POINTS,
                             f"trajectory with {n} points (> supervisor.max_trajectory_points = {self.limit})")
        if self._job is None:
            self._job = (digest, self._worker.submit(self._check, data))
            return Receipted(Receipt.VALIDATING)
        self._next = (digest, data)
        return Receipted(Receipt.WAITING)

    @property
    def ready(self) -> bool:
        """A validation has finished and waits to be taken by :meth:`poll`."""
        return self._job is not None and self._job[1].done()

    def poll(self) -> Validated | None:
        """The finished validation, if any (then the waiting message, if any, starts)."""
        if not self.ready:
            return None
        digest, fut = self._job
        self._job = None
        self._last_digest = digest
        try:
            result = fut.result()
        except Exception as exc:  # noqa: BLE001 - bytes that do not decode must not end the node
            result = Validated(Outcome.INVALID, None, None, str(TrajectoryError(str(exc))))
        if result.outcome is not Outcome.INVALID:
            self._last_msg = result.msg  # the last message that validated: its re-sends are not run again
        if self._next is not None:
            (digest, data), self._next = self._next, None
            if digest != self._last_digest:
                self._job = (digest, self._worker.submit(self._check, data))
        return result

    def _check(self, data: bytes) -> Validated:
        """Worker thread: decode, recognise a repeat by content (padding may differ), validate."""
        msg = self._decode(data)
        if self._last_msg is not None and msg == self._last_msg:
            return Validated(Outcome.SAME_AS_LAST, msg)
        try:
            return Validated(Outcome.VALID, msg, self._convert(msg))
        except BaxterDacError as exc:
            return Validated(Outcome.INVALID, msg, None, str(exc))
        except Exception as exc:  # noqa: BLE001 - a malformed message must not end the node
            return Validated(Outcome.INVALID, msg, None, str(TrajectoryError(str(exc))))

    def submit(self, fn: Callable, *args: object) -> concurrent.futures.Future:
        """Run another validation job (an action goal's) on the same worker, off the control path."""
        return self._worker.submit(fn, *args)

    def close(self) -> None:
        """Stop the worker (a running validation is abandoned)."""
        self._worker.shutdown(wait=False, cancel_futures=True)
