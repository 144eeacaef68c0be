"""Rate-limited reporting of rejected inputs and of repeating log lines (pure: no ROS).

A flood of bad messages must neither flood the log nor hide its cause. :class:`RejectLog`
counts rejections per *source* (a topic) and per reason. The first rejection of a source is
reported at once with its reason; later ones at most once per ``period_s`` as one summary
line ("N more rejected in the last 1.0 s, last reason: ..."). A change of reason does not
reset the throttle (it did, and a mixed flood wrote 2046 lines in 4 s). :class:`LineThrottle` does the
same for the node's own lines of one template (1503 action goals in 3 s had logged 344 lines).
"""

from __future__ import annotations

import dataclasses
import re


@dataclasses.dataclass
class _Source:
    last_report_s: float = -float("inf")
    pending: int = 0
    last_reason: str = ""


class RejectLog:
    """Counts and throttles rejections.

    Args:
        period_s: [s] minimum time between two report lines of one source.

    Attributes:
        counts: ``(source, reason) -> number of rejections`` since start (for diagnostics).

    """

    def __init__(self, period_s: float = 1.0) -> None:
        """Start with no rejections."""
        self.period_s = float(period_s)
        self.counts: dict[tuple[str, str], int] = {}
        self._sources: dict[str, _Source] = {}

    def reject(self, source: str, reason: str, now_s: float, detail: str = "") -> str | None:
        """Record one rejection; return the line to log now, or None (throttled).

        Args:
            source: where the input came from, e.g. ``/robot/joint_states``.
            reason: a short, stable category ("stamp ahead of the clock"), counted.
            now_s: [s] a monotonic time (the node's steady clock).
            detail: the full message of this rejection (shown in the report line).

        """
        key = (source, reason)
        self.counts[key] = self.counts.get(key, 0) + 1
        src = self._sources.setdefault(source, _Source())
        src.pending += 1
        src.last_reason = detail or reason
        if now_s - src.last_report_s < self.period_s:
            return None
        if src.last_report_s == -float("inf"):
            line = f"rejected {source}: {src.last_reason}"
        else:
            line = (f"rejected {src.pending} message(s) on {source} in the last {self.period_s:g} s; "
                    f"last: {src.last_reason}")
        src.last_report_s = now_s
        src.pending = 0
        return line

    def flush(self, now_s: float) -> list[str]:
        """Summary lines of throttled rejections whose period has passed (call periodically)."""
        lines = []
        for source, src in self._sources.items():
            if src.pending and now_s - src.last_report_s >= self.period_s:
                lines.append(f"rejected {src.pending} message(s) on {source} in the last {self.period_s:g} s; "
                             f"last: {src.last_reason}")
                src.last_report_s = now_s
                src.pending = 0
        return lines

    def total(self, source: str | None = None) -> int:
        """Rejections so far (of ``source``, or all)."""
        return sum(n for (s, _), n in self.counts.items() if source is None or s == source)


MAX_KINDS = 256  # kinds remembered at most (a text quoting a message's names can make new ones)
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_QUOTED = re.compile(r"'[^']*'|\"[^\"]*\"")


def line_kind(text: str) -> str:
    """A log line with its quoted parts and numbers taken out: lines of one template share it.

    Quoted parts are what a message brought (joint names of a goal, a topic): random names in a flood of
    goals must not make every line a template of its own.
    """
    return _NUMBER.sub("#", _QUOTED.sub("'…'", text))


@dataclasses.dataclass
class _Kind:
    window_s: float
    lines: int = 0
    held: int = 0
    last: tuple[str, str] = ("info", "")


class LineThrottle:
    """At most ``burst`` log lines of one kind (:func:`line_kind`) per ``period_s``; the rest counted.

    The held lines of a kind are summarised in one line ("N more like this in the last 1 s, the last: …")
    before the next line of that kind, or by :meth:`flush`. Lines of another template pass: distinct events
    are never held behind a repeating one. Hand-written: rclpy's ``throttle_duration_sec`` throttles one
    call site and drops the lines it skips without a count.

    Args:
        period_s: [s] the window.
        burst: lines of one kind let through per window.

    """

    def __init__(self, period_s: float = 1.0, burst: int = 3) -> None:
        """Start with no line seen."""
        self.period_s = float(period_s)
        self.burst = int(burst)
        self._kinds: dict[str, _Kind] = {}

    def _summary(self, k: _Kind) -> tuple[str, str]:
        line = (k.last[0], f"{k.held} more line(s) like this in the last {self.period_s:g} s, the last: {k.last[1]}")
        k.held = 0
        return line

    def admit(self, level: str, text: str, now_s: float) -> list[tuple[str, str]]:
        """The (level, line) pairs to log now for this line: none (held), the line, or a summary and the line."""
        key = line_kind(text)
        if key not in self._kinds and len(self._kinds) >= MAX_KINDS:  # forget the kinds that hold nothing
            self._kinds = {n: x for n, x in self._kinds.items() if x.held}
        k = self._kinds.setdefault(key, _Kind(now_s))
        out = []
        if not 0.0 <= now_s - k.window_s < self.period_s:  # a new window (or the clock went back)
            if k.held:
                out.append(self._summary(k))
            k.window_s, k.lines = now_s, 0
        k.lines += 1
        if k.lines <= self.burst:
            out.append((level, text))
        else:
            k.held += 1
            k.last = (level, text)
        return out

    def admit_all(self, lines: list[tuple[str, str]], now_s: float) -> list[tuple[str, str]]:
        """:meth:`admit` for each (level, line), in order."""
        return [x for level, text in lines for x in self.admit(level, text, now_s)]

    def flush(self, now_s: float) -> list[tuple[str, str]]:
        """Summaries of the kinds whose window has passed with lines held (call periodically)."""
        out = []
        for k in self._kinds.values():
            if k.held and not 0.0 <= now_s - k.window_s < self.period_s:
                out.append(self._summary(k))
                k.window_s, k.lines = now_s, 0
        return out
