"""Rate-limited reporting of rejected inputs (pure: no ROS).

A flood of bad messages must neither flood the log nor hide its cause. :class:`RejectLog`
counts rejections per *source* (a topic) and per reason. The first rejection of a source is
reported at once with its reason; later ones at most once per ``period_s`` as one summary
line ("N more rejected in the last 1.0 s, last reason: ..."). A change of reason does not
reset the throttle (it did, and a mixed flood wrote 2046 lines in 4 s).
"""

from __future__ import annotations

import dataclasses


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
