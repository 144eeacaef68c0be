"""When the controller node runs a control period: pacing of the timer mode and the time of an on-state period.

Timer mode: the robot's states and the node's timer run at the same rate on different clocks, so their
phase drifts over a whole period. Stepped at the tick, a state would wait up to one period and the
command's delay sweep 0–10 ms; near a whole period of delay Table 2 is unstable on W1 (offline with
``command_delay_s`` 9 ms: W1 past its velocity limit). So a new state is stepped when it arrives, at most
one step per half period and at the control rate on average (a token bucket, :class:`StatePacer`), and
the tick runs the period only when no state was stepped for 1.5 periods: the supervisor's view when the
states stop (staleness, HOLD) and the position commands of a HOLD.

On-state mode (lockstep, replay): each new state is one period of the robot's clock, whose ``/clock`` may
arrive before or after it; :func:`on_state_time` picks the period's time.
"""

from __future__ import annotations

import math

STATE_STEP_SPACING = 0.5  # [periods] a new state is stepped on arrival if the last period ran this long ago
STEP_TOKENS_MAX = 1.5  # [steps] the bucket's size (2.0 let two steps come 5 ms apart at 100 Hz)
TICK_DEFER_PERIODS = 1.5  # [periods] a tick runs the period only when no state was stepped for this long
#: on-state mode: a state may lead the separately delivered /clock by this many periods (a replay's
#: /clock can trail its states; lockstep's by one period); a state further ahead is judged against /clock.
ON_STATE_CLOCK_LAG_PERIODS = 50
ON_STATE_MAX_STEP_PERIODS = 5  # on-state mode: a state at most this many periods after the last is the next period


class StatePacer:
    """Timer mode: whether a state is stepped on arrival, and whether the watchdog tick runs the period.

    Times are the steady clock [s]; ``dt`` [s] is the control period.
    """

    def __init__(self, dt: float, t0: float) -> None:
        """A pacer with one step token at steady time ``t0`` [s]."""
        self.dt = dt
        self._tokens, self._tokens_t = 1.0, t0
        self.last_step = -math.inf  # [s] the last period that used a new state
        self.last_control = -math.inf  # [s] the last period run, stepped or not

    def tokens(self, t: float) -> float:
        """The step tokens at ``t`` (one per control period since the last call, at most STEP_TOKENS_MAX)."""
        self._tokens = min(STEP_TOKENS_MAX, self._tokens + (t - self._tokens_t) / self.dt)
        self._tokens_t = t
        return self._tokens

    def step_on_arrival(self, t: float) -> bool:
        """A new valid state arrived at ``t``: whether to run the period now."""
        return self.tokens(t) >= 1.0 and t - self.last_control >= STATE_STEP_SPACING * self.dt

    def tick_due(self, t: float) -> bool:
        """The timer fired at ``t``: whether it runs the period (no state was stepped lately)."""
        return (t - self.last_step >= TICK_DEFER_PERIODS * self.dt
                and t - self.last_control >= STATE_STEP_SPACING * self.dt)

    def ran(self, t: float, stepped: bool) -> None:
        """A period ran at ``t``; ``stepped``: it used a new state (it spends a token)."""
        self.last_control = t
        if stepped:
            self.last_step = t
            self._tokens = self.tokens(t) - 1.0


def on_state_time(stamp: float, now: float, last_stamp: float, last_now: float, dt: float,
                  future_tolerance_s: float) -> float:
    """On-state mode: the time [s] of the period a state stamped ``stamp`` starts.

    A plausible next period (newer than the last state, at most ON_STATE_MAX_STEP_PERIODS later, not
    further ahead of ``now`` than the clock lag allows) runs at its stamp. A time earlier than the period
    already run (``last_now``) but within the lag (the clock trails the states, or a state came out of
    order) is that period's time: not a restart, which sends the clock back by more.

    Args:
        stamp: [s] the state's stamp.
        now: [s] the node's clock.
        last_stamp: [s] the last accepted state's stamp (-inf: none).
        last_now: [s] the time of the last period run.
        dt: [s] the control period.
        future_tolerance_s: [s] how far ahead of the clock a state may be (the loop's tolerance).

    """
    lag = ON_STATE_CLOCK_LAG_PERIODS * dt
    if (stamp > last_stamp and stamp - now <= max(future_tolerance_s, lag)
            and (not math.isfinite(last_stamp) or stamp - last_stamp <= ON_STATE_MAX_STEP_PERIODS * dt)):
        now = stamp
    if last_now - lag < now < last_now:
        now = last_now
    return now
