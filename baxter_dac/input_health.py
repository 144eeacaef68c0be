"""Judging the controller's inputs over time, so a stop has a cause a user can act on (pure: no ROS).

* :class:`ClockMonitor` judges every ``/clock`` sample: a negative or malformed time is refused (rclpy
  raises on it inside its own time source), a one-sample jump is reported once, and a clock that
  advances in steps coarser than the stamps can be judged against (``future_tolerance_s``) is named
  as the cause of the hold it leads to.
* :class:`StarvationMonitor` notices when *every* joint state has been rejected for a while and
  names the last reason with the counts ("every joint state rejected for 1.0 s: …").

Both return typed verdicts; the node logs and sets the loop's inhibit from them
(:meth:`baxter_dac.loop.TrackingLoop.set_inhibit`, sources ``clock`` and ``input``).
"""

from __future__ import annotations

import dataclasses
import enum
from collections import deque

import numpy as np

NSEC_PER_S = 1_000_000_000
#: [s] a /clock step larger than this (forward) or any step back is reported as a jump.
JUMP_REPORT_S = 1.0
#: distinct /clock steps over which the clock's resolution is judged.
RESOLUTION_WINDOW = 20
#: [s] no accepted joint state for this long, with states arriving, is starvation.
STARVATION_WINDOW_S = 1.0
#: rejected states in that window at least (a trickle of one bad state is not starvation).
STARVATION_MIN_REJECTED = 5


class ClockVerdict(enum.Enum):
    """What became of one /clock sample."""

    OK = "ok"
    NEGATIVE = "negative time"
    MALFORMED = "nanosec out of range"
    JUMP_FORWARD = "jumped forward"
    JUMP_BACK = "jumped back"


@dataclasses.dataclass(frozen=True)
class ClockJudgement:
    """A /clock sample's verdict, its time [s] (NaN when refused) and a line to log (empty: none)."""

    verdict: ClockVerdict
    t_s: float
    text: str = ""

    @property
    def usable(self) -> bool:
        """Whether the sample may set the clock (jumps are usable: the loop judges what they mean)."""
        return self.verdict not in (ClockVerdict.NEGATIVE, ClockVerdict.MALFORMED)


class ClockMonitor:
    """Judges /clock samples and the clock's resolution against the control period.

    Args:
        dt: [s] the control period.
        future_tolerance_s: [s] how far a state's stamp may lead the clock (``future_tolerance_s``).

    """

    def __init__(self, dt: float, future_tolerance_s: float) -> None:
        """Start with no sample."""
        self.dt = float(dt)
        self.future_tolerance_s = float(future_tolerance_s)
        self.last_s: float | None = None
        self._steps: deque[float] = deque(maxlen=RESOLUTION_WINDOW)  # [s] distinct forward steps

    def judge(self, sec: int, nanosec: int) -> ClockJudgement:
        """Judge a ``builtin_interfaces/Time`` given as (sec, nanosec)."""
        sec, nanosec = int(sec), int(nanosec)
        if sec < 0:
            return ClockJudgement(ClockVerdict.NEGATIVE, float("nan"),
                                  f"/clock sample with a negative time ({sec} s, {nanosec} ns) ignored (a second "
                                  "clock source, a replay, a simulator restarting near 0?)")
        if not 0 <= nanosec < NSEC_PER_S:
            return ClockJudgement(ClockVerdict.MALFORMED, float("nan"),
                                  f"/clock sample with nanosec = {nanosec} (expected 0..999999999) ignored")
        t = sec + nanosec * 1e-9
        last, self.last_s = self.last_s, t
        if last is None or t == last:
            return ClockJudgement(ClockVerdict.OK, t)
        step = t - last
        if step < 0:
            self._steps.clear()
            return ClockJudgement(ClockVerdict.JUMP_BACK, t,
                                  f"/clock jumped back by {-step:.3f} s (from {last:.3f} s to {t:.3f} s)")
        self._steps.append(step)
        if step > JUMP_REPORT_S:
            self._steps.pop()  # a jump is not the clock's resolution
            return ClockJudgement(ClockVerdict.JUMP_FORWARD, t,
                                  f"/clock jumped forward by {step:.3f} s (from {last:.3f} s to {t:.3f} s)")
        return ClockJudgement(ClockVerdict.OK, t)

    @property
    def resolution_s(self) -> float:
        """[s] the median step of the clock over the last distinct samples (NaN before enough of them)."""
        if len(self._steps) < RESOLUTION_WINDOW // 2:
            return float("nan")
        return float(np.median(self._steps))

    def coarse(self) -> str | None:
        """The cause to hold for when the clock is too coarse for the control loop, else None.

        Too coarse: its median step exceeds both the stamps' tolerance (states between two clock
        ticks are then ahead of the clock) and two control periods.
        """
        r = self.resolution_s
        if not np.isfinite(r) or r <= max(self.future_tolerance_s, 2.0 * self.dt):
            return None
        return (f"/clock advances in {r:.3g} s steps, coarser than the {self.dt:g} s control period "
                f"(states are judged against it within future_tolerance_s = {self.future_tolerance_s:g} s): "
                "publish /clock at the control rate, or run without use_sim_time")


class StarvationMonitor:
    """Notices a stream of joint states of which none is accepted.

    Args:
        window_s: [s] how long no state may be accepted while states arrive.
        min_rejected: rejected states in that time at least.

    """

    def __init__(self, window_s: float = STARVATION_WINDOW_S, min_rejected: int = STARVATION_MIN_REJECTED) -> None:
        """Start with nothing seen."""
        self.window_s = float(window_s)
        self.min_rejected = int(min_rejected)
        self._since: float | None = None  # [s] first rejection after the last accepted state
        self._rejected = 0
        self._last_reason = ""

    def accepted(self) -> None:
        """A state was accepted: the stream is not starved."""
        self._since, self._rejected = None, 0

    def rejected(self, reason: str, now: float) -> None:
        """A state was rejected at ``now`` [s] (steady time) for ``reason``."""
        if self._since is None:
            self._since = now
        self._rejected += 1
        self._last_reason = reason

    def cause(self, now: float) -> str | None:
        """The cause to hold for when every state has been rejected for ``window_s``, else None."""
        if self._since is None or self._rejected < self.min_rejected or now - self._since < self.window_s:
            return None
        return (f"every joint state rejected: {self._last_reason} ({self._rejected} states in "
                f"{now - self._since:.0f} s, none accepted)")


class SimClock:
    """The loop's time with ``use_sim_time``: the newer of rclpy's ROS clock and this node's own /clock reader.

    rclpy's time source sets the ROS clock from a best-effort reader in a callback of its own: a /clock
    sample lost under load is not repaired, and that callback can run after the states queued beside it,
    which makes real states look ahead of the clock. The node therefore also reads /clock itself (reliable,
    depth 1, taken right before a stamp is judged) and the newer of the two is the time: a best-effort
    /clock publisher never matches that reader, and with a reliable source that stopped beside a
    best-effort one that went on, the own reader alone would freeze the loop. Every sample of the own
    reader is judged by a :class:`ClockMonitor` first.
    """

    def __init__(self, monitor: ClockMonitor) -> None:
        """No sample taken yet."""
        self.monitor = monitor
        self.own_s: float | None = None  # [s] newest usable sample of the own reader

    def take(self, sec: int, nanosec: int) -> ClockJudgement:
        """Judge one sample of the own reader; a usable one becomes the newest."""
        judged = self.monitor.judge(sec, nanosec)
        if judged.usable:
            self.own_s = judged.t_s
        return judged

    def now(self, ros_now: float) -> float:
        """[s] the time: the newer of ``ros_now`` (rclpy's clock) and the own reader's newest sample."""
        return ros_now if self.own_s is None else max(self.own_s, ros_now)

    def waiting_for_first(self, now: float) -> bool:
        """No /clock sample yet and the clock at 0 or before: nothing can be anchored to it yet.

        A trajectory taken now would be anchored at t = 0 and skipped when the clock then starts at
        100 s. A /clock at 0 (lockstep's start) is a clock once a sample came.
        """
        return self.own_s is None and now <= 0.0
