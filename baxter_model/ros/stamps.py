"""builtin_interfaces Time and Duration to and from seconds."""

from __future__ import annotations

from builtin_interfaces.msg import Duration, Time


def stamp_to_s(stamp: Time) -> float:
    """[s] from a builtin_interfaces/Time."""
    return stamp.sec + 1e-9 * stamp.nanosec


def s_to_stamp(t: float) -> Time:
    """builtin_interfaces/Time from seconds (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def s_to_duration(t: float) -> Duration:
    """builtin_interfaces/Duration from seconds."""
    ns = int(round(t * 1e9))
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


__all__ = ["s_to_duration", "s_to_stamp", "stamp_to_s"]
