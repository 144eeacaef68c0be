"""A guard in front of rclpy's own ``/clock`` subscription (the one its TimeSource makes for ``use_sim_time``).

rclpy turns each /clock message into a ``Time`` inside its callback; a negative time raises
``ValueError`` there, in the executor, before any check of ours runs, and the node died with it.
:func:`guard_time_source` wraps that subscription's callback: a sample that
:class:`baxter_dac.input_health.ClockMonitor` refuses is dropped and reported through ``on_refused``;
every other sample reaches rclpy unchanged. rclpy keeps its callback as the subscription's
``callback`` attribute and makes the subscription when ``use_sim_time`` becomes true, so the guard
is applied after the node's parameters are declared (and again if the subscription is remade).
"""

from __future__ import annotations

from collections.abc import Callable

from baxter_dac.input_health import ClockJudgement, ClockMonitor


def guard_time_source(node: object, on_refused: Callable[[ClockJudgement], None]) -> bool:
    """Wrap the /clock callback of ``node``'s time source; whether there was one to wrap."""
    ts = getattr(node, "_time_source", None)
    sub = getattr(ts, "_clock_sub", None)
    if sub is None:
        return False
    inner = sub.callback
    if getattr(inner, "_baxter_dac_guarded", False):
        return True
    check = ClockMonitor(1.0, 1.0)  # validity only: resolution and jumps are the node's own monitor's

    def guarded(msg: object) -> None:
        judged = check.judge(msg.clock.sec, msg.clock.nanosec)
        if not judged.usable:
            on_refused(judged)
            return
        inner(msg)

    guarded._baxter_dac_guarded = True  # type: ignore[attr-defined]
    sub.callback = guarded
    return True
