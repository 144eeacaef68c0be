"""A torque command that oscillates between its limits: the supervisor's limit-cycle check.

Table 2's wrist gains have little margin to delay (docs/performance.md): on a loaded host, with commands
7–22 ms apart at 100 Hz, W1's command ran a 40 Hz limit cycle between −15 and +15 N·m (its limit) for
0.15 s without any other check firing. The arm barely moves in such a cycle (the path and velocity
checks stay quiet, and the saturation check needs one joint saturated for 0.5 s without a break), but
the gearbox takes full-torque reversals every 10 ms. This check names it.

A **swing** of joint j is a reversal of its command's direction by at least ``swing_nm[j]`` [N·m]: the
command fell that far below the highest value since the last reversal, or rose that far above the lowest
(a peak detector with hysteresis, so the count does not depend on the control rate). A joint that swings
``swings`` times within ``window_s`` oscillates. Tracking that moves the arm reverses a torque once per
move, smoothly; full-limit reversals several times in a tenth of a second are a limit cycle.

Plain numpy, no ROS: :class:`baxter_dac.loop.TrackingLoop` calls :meth:`OscillationMonitor.observe` with
every torque it sends.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_model.errors import ConfigError
from baxter_model.joints import N_JOINTS, per_joint


@dataclasses.dataclass(frozen=True)
class Oscillation:
    """A joint found oscillating: its index, how many swings in how long, and the line for the log."""

    joint: int  # 0-based, JOINT_NAMES order
    swings: int
    span_s: float  # [s] from the first counted swing to the last
    text: str


class OscillationMonitor:
    """Counts each joint's torque swings (reversals by at least ``swing_nm``) over a sliding window.

    Args:
        swing_nm: [N·m] (7,) or scalar: the reversal that counts as a swing (hysteresis), > 0.
        window_s: [s] the window the swings are counted in, > 0.
        swings: swings within the window that make an oscillation, >= 2 (0: the check is off).

    """

    def __init__(self, swing_nm: object, window_s: float, swings: int) -> None:
        """Check the settings and start with no history."""
        self.swing_nm = per_joint(swing_nm, "swing_nm")  # [N·m] (7,)
        if np.any(self.swing_nm <= 0):
            raise ConfigError(f"swing_nm: expected 7 values > 0, got {self.swing_nm.tolist()}")
        if not np.isfinite(window_s) or window_s <= 0:
            raise ConfigError(f"window_s: expected a finite value > 0, got {window_s}")
        if int(swings) != swings or swings < 0 or swings == 1:
            raise ConfigError(f"swings: expected 0 (off) or an integer >= 2, got {swings}")
        self.window_s = float(window_s)
        self.swings = int(swings)
        self.reset()

    @property
    def enabled(self) -> bool:
        """The check is on (``swings`` > 0)."""
        return self.swings > 0

    def reset(self) -> None:
        """Forget the history (after a HOLD: the law starts afresh)."""
        self._hi: np.ndarray | None = None  # [N·m] (7,) highest command since the last reversal (None: no command)
        self._lo: np.ndarray | None = None  # [N·m] (7,) lowest command since the last reversal
        self._dir = np.zeros(N_JOINTS)  # +1 rising (a fall ends it), -1 falling, 0 not yet known
        self._times: list[list[float]] = [[] for _ in range(N_JOINTS)]  # [s] each joint's swings in the window

    def observe(self, now: float, tau: np.ndarray) -> Oscillation | None:
        """The command ``tau`` [N·m] (7,) sent at clock time ``now`` [s]: an oscillating joint, or None.

        With several joints oscillating, the one with the most swings in the window (the lowest index on a
        tie) is named.
        """
        if not self.enabled:
            return None
        if self._hi is None:
            self._hi, self._lo = tau.copy(), tau.copy()
            return None
        hi, lo, h = self._hi, self._lo, self.swing_nm
        np.maximum(hi, tau, out=hi)
        np.minimum(lo, tau, out=lo)
        fell = (self._dir >= 0) & (hi - tau >= h)  # from a peak down by a swing
        rose = (self._dir <= 0) & (tau - lo >= h)  # from a trough up by a swing
        turned = fell | rose
        if not turned.any():
            return None
        counted = turned & (self._dir != 0)  # the first move only sets the direction
        self._dir = np.where(fell, -1.0, np.where(rose, 1.0, self._dir))
        hi[turned] = tau[turned]
        lo[turned] = tau[turned]
        found: Oscillation | None = None
        for j in np.flatnonzero(counted):
            times = self._times[j]
            times.append(now)
            while times[0] <= now - self.window_s:
                times.pop(0)
            if len(times) >= self.swings and (found is None or len(times) > found.swings):
                span = times[-1] - times[0]
                found = Oscillation(int(j), len(times), span,
                                    f"joint {j + 1} oscillates: its torque reversed by >= {h[j]:.1f} N·m "
                                    f"{len(times)} times in {span * 1e3:.0f} ms (supervisor.oscillation_swings = "
                                    f"{self.swings} within {self.window_s:g} s)")
        return found
