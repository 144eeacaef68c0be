"""What a recording lost, per topic: the recorder's loss accounting (pure: no rclpy).

Two ways a message can be missing from the file: it never arrived (a reliable writer whose history was full
dropped it before a slow reader acknowledged it; a best-effort one just drops), seen as a gap in the writer's
publication sequence numbers (:class:`SequenceGaps`); or it arrived and could not be written (a full disk),
counted where the write failed. :class:`LossAccount` keeps both and the messages written, and makes the
recorder's closing line. rmw's message-lost events are not used: with Fast DDS they also counted the samples a
writer sent before the recorder matched it (192 "lost" /clock messages of a file that held every one).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path


class SequenceGaps:
    """Messages missing between consecutive ones of a topic, from the writer's publication sequence numbers.

    The middleware's message info carries the writer's sequence number but not which writer sent it, so a jump
    counts only while the topic has one publisher (``publishers(topic)`` is asked only at a jump); a number that does
    not increase is a new or another writer and restarts the count, and the jump right after such a switch is not
    counted either (it can be the switch back: a best-effort writer that came and went beside a reliable one
    had been reported as 1000 lost messages).
    """

    def __init__(self) -> None:
        """No topic seen yet."""
        self.last: dict[str, int] = {}
        self.missing: dict[str, int] = {}
        self._switched: set[str] = set()  # topics whose last step was to another writer

    def see(self, topic: str, seq: int | None, publishers: Callable[[str], int]) -> None:
        """Account for one message of ``topic`` with sequence number ``seq`` (None: the middleware gives none)."""
        if seq is None:
            return
        last = self.last.get(topic)
        self.last[topic] = seq
        if last is None:
            return
        if seq <= last:
            self._switched.add(topic)
        elif seq == last + 1:
            self._switched.discard(topic)
        elif topic in self._switched:
            self._switched.discard(topic)
        elif publishers(topic) == 1:
            self.missing[topic] = self.missing.get(topic, 0) + seq - last - 1


class LossAccount:
    """Per topic: messages written, writes that failed, and sequence gaps; the closing summary."""

    def __init__(self) -> None:
        """Nothing counted yet."""
        self.gaps = SequenceGaps()
        self.received: dict[str, int] = {}  # topic -> messages written to the file
        self.failed: dict[str, int] = {}  # topic -> messages that arrived and could not be written

    def written(self, topic: str) -> None:
        """One message of ``topic`` is in the file."""
        self.received[topic] = self.received.get(topic, 0) + 1

    def write_failed(self, topic: str) -> None:
        """One message of ``topic`` arrived but could not be written."""
        self.failed[topic] = self.failed.get(topic, 0) + 1

    def lost_by_topic(self) -> dict[str, int]:
        """Messages not in the file per topic (sequence gaps plus failed writes), only topics that lost some."""
        names = set(self.gaps.missing) | set(self.failed)  # each holds only counts > 0
        return {t: self.gaps.missing.get(t, 0) + self.failed.get(t, 0) for t in names}

    def summary(self, path: Path | str) -> str:
        """The closing line: messages written per topic, then the losses per topic."""
        total = sum(self.received.values())
        per = ", ".join(f"{t} {n}" for t, n in sorted(self.received.items()))
        lost = self.lost_by_topic()
        where = f" ({', '.join(f'{t} {n}' for t, n in sorted(lost.items()))})" if lost else ""
        return f"wrote {total} messages to {path} ({per}); lost {sum(lost.values())}{where}"
