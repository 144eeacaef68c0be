"""Run-time gain changes: what a ``ros2 param set`` of a gain may do (pure: no ROS).

A change is judged against two references:

* the **ceiling**: the gains the node started with (``reference``). Every element of every gain may be
  at most ``factor`` times, and at least 1/``factor`` times, its start value, with the same sign; an
  element that started at 0 stays 0. So no sequence of allowed steps can reach what a single step may
  not (ten doublings of α1 had reached ×1024);
* the **step**: the same factor against the gains in force, and at least ``interval_s`` since the last
  accepted change (no ramp of sets).

Every gain is covered — adaptation rates, initial values, the PID part of the DAC (eq. 23: p2, p3, δ,
ρ) and the PID's own gains — except two kinds that may move only towards the safe side of their start
value: bounds (``*_max``, ``i_clamp``: may be lowered, to > 0) and leakage rates (``sigma_*``: may be
raised up to ``factor`` × start, or from 0 up to :data:`SIGMA_CEILING`, never lowered below the start).

:meth:`GainPolicy.judge` returns a typed :class:`GainVerdict`; the node turns a refusal into the
reason of the parameter service's answer.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np

#: [1/s] a leakage rate that started at 0 may be raised up to this (σ·dt stays far below 1 at 100 Hz).
SIGMA_CEILING = 10.0


class GainRule(enum.Enum):
    """Why a gain change was refused (or ``OK``)."""

    OK = "ok"
    TOO_SOON = "too soon after the last change"
    STEP = "step larger than the factor allowed per set"
    CEILING = "beyond the factor allowed from the start value"
    SIGN = "changes sign"
    FROM_ZERO = "an element that started at 0 stays 0"
    BOUND_RAISED = "a bound may only be lowered"
    LEAK_LOWERED = "a leakage rate may only be raised"


@dataclasses.dataclass(frozen=True)
class GainVerdict:
    """The judgement of one change: ``rule`` (OK when accepted) and, when refused, where and why."""

    rule: GainRule
    name: str = ""
    joint: int = -1
    old: float = 0.0
    new: float = 0.0
    limit: float = 0.0
    text: str = ""

    @property
    def ok(self) -> bool:
        """Whether the change is accepted."""
        return self.rule is GainRule.OK


def _kind(name: str) -> str:
    if name.endswith("_max") or name == "i_clamp":
        return "bound"
    if name.startswith("sigma_"):
        return "leak"
    return "gain"


class GainPolicy:
    """The rule for run-time gain changes of one controller.

    Args:
        reference: the start gains, ``name -> (7,)`` (the ceiling is judged against these).
        factor: largest ratio allowed, per set and from the start value (``supervisor.max_gain_change``).
        interval_s: [s] shortest time between two accepted changes (``supervisor.gain_change_interval_s``).

    """

    def __init__(self, reference: Mapping[str, np.ndarray], factor: float, interval_s: float) -> None:
        """Keep a copy of the reference gains."""
        self.reference = {k: np.array(v, dtype=float).ravel() for k, v in reference.items()}
        self.factor = float(factor)
        self.interval_s = float(interval_s)
        self._last_accept = -np.inf  # [s] time of the last accepted change

    @classmethod
    def of(cls, start_gains: object, factor: float, interval_s: float) -> GainPolicy:
        """The policy around a law's start gains (a dataclass; None or another object: no gains to change)."""
        ref = dataclasses.asdict(start_gains) if dataclasses.is_dataclass(start_gains) else {}
        return cls(ref, factor, interval_s)

    def judge(self, current: Mapping[str, np.ndarray], new: Mapping[str, np.ndarray], now: float) -> GainVerdict:
        """Judge changing the gains in ``new`` (the others stay) at time ``now`` [s]; nothing is changed.

        ``current`` are the gains in force. Names absent from the reference are not judged here (the
        caller has checked that they belong to the running controller).
        """
        since = now - self._last_accept
        if since < self.interval_s:
            return GainVerdict(GainRule.TOO_SOON, limit=self.interval_s,
                               text=f"gains were changed {since:.2f} s ago: wait {self.interval_s - since:.2f} s "
                                    f"(supervisor.gain_change_interval_s)")
        for name, value in new.items():
            if name not in self.reference:
                continue
            ref = self.reference[name]
            cur = np.asarray(current.get(name, ref), dtype=float).ravel()
            b = np.asarray(value, dtype=float).ravel()
            for j in range(min(ref.size, b.size, cur.size)):
                v = self._element(name, j, float(ref[j]), float(cur[j]), float(b[j]))
                if v is not None:
                    return v
        return GainVerdict(GainRule.OK)

    def accepted(self, now: float) -> None:
        """Record that a change was applied at ``now`` [s] (starts the interval)."""
        self._last_accept = float(now)

    def _element(self, name: str, j: int, ref: float, cur: float, new: float) -> GainVerdict | None:
        f = self.factor
        kind = _kind(name)
        where = f"{name}[{j}]"
        if kind == "bound":
            if new > ref or not new > 0.0:
                return GainVerdict(GainRule.BOUND_RAISED, name, j, cur, new, ref,
                                   f"{where}: {new:g} is not in (0, {ref:g}] (a bound may only be lowered from "
                                   "its start value at run time)")
            return None
        if kind == "leak":
            top = f * ref if ref > 0.0 else SIGMA_CEILING
            if new < ref:
                return GainVerdict(GainRule.LEAK_LOWERED, name, j, cur, new, ref,
                                   f"{where}: {new:g} is below its start value {ref:g} (a leakage rate may only "
                                   "be raised at run time)")
            if new > top:
                why = f"×{f:g} its start value" if ref > 0 else "for a leakage that started at 0"
                return GainVerdict(GainRule.CEILING, name, j, cur, new, top,
                                   f"{where}: {new:g} is above the ceiling {top:g} ({why})")
            return None
        if ref == 0.0:
            if new != 0.0:
                return GainVerdict(GainRule.FROM_ZERO, name, j, cur, new, 0.0,
                                   f"{where}: started at 0 and stays 0 at run time (a ratio from 0 is unbounded; "
                                   "set it in the parameters file and restart)")
            return None
        if new == 0.0 or np.sign(new) != np.sign(ref):
            return GainVerdict(GainRule.SIGN, name, j, cur, new, ref,
                               f"{where}: {new:g} has not the sign of its start value {ref:g}")
        if cur != 0.0:
            ratio = new / cur
            if not (1.0 / f) <= ratio <= f:
                return GainVerdict(GainRule.STEP, name, j, cur, new, cur * (f if ratio > 1 else 1.0 / f),
                                   f"{where}: change from {cur:g} to {new:g} exceeds the factor {f:g} allowed per "
                                   "set (supervisor.max_gain_change); change it in steps")
        lo, hi = sorted((ref / f, ref * f))
        if not lo <= new <= hi:
            return GainVerdict(GainRule.CEILING, name, j, cur, new, hi if abs(new) > abs(ref) else lo,
                               f"{where}: {new:g} is outside [{lo:g}, {hi:g}], ×{f:g} around its start value "
                               f"{ref:g} (supervisor.max_gain_change, judged from the start so that steps cannot "
                               "add up; restart with a new parameters file to go further)")
        return None
