"""The controller's diagnostics status, built from a snapshot of the loop and its surroundings (pure: no ROS).

The ROS shell fills a :class:`Snapshot` once a second and publishes the returned :class:`Status` as one
``diagnostic_msgs/DiagnosticStatus`` (levels as its OK/WARN/ERROR bytes).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np

from baxter_dac.loop import Mode
from baxter_dac.robot_policy import RobotState

ROBOT_STATE_STALE_S = 2.0  # [s] a /robot/state older than this is not a robot state any more
START_GRACE_S = 2.0  # [s] after start, missing peers are not yet a problem (discovery takes this long)


def periods_per_sample(rate_hz: float, control_rate_hz: float) -> int:
    """Stepped periods between two samples of a stream at ``rate_hz`` [Hz] (0: no stream).

    Counted in periods, not wall time, so that lockstep (faster than real time) and real time give the same
    samples; a rate at or above the control rate is every period.
    """
    if rate_hz <= 0:
        return 0
    return max(1, round(control_rate_hz / rate_hz))


class Level(enum.IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2


@dataclasses.dataclass
class Snapshot:
    """What the status is made from (counts since start unless said otherwise)."""

    mode: Mode
    reason: str
    steps_per_s: float  # [Hz] periods that used a new state, over the last diagnostics interval
    nominal_hz: float  # [Hz] control_rate_hz
    missed: int  # periods without a new state
    holds: int
    commands_sent: int
    headroom: float  # [1] min over joints of 1 - peak |τ| / limit over the interval (1: no step)
    state_publishers: int  # publishers of the joint states
    commanders: int  # publishers of the joint command topic, this node included
    command_readers: int  # subscribers of the joint command topic
    robot: RobotState | None  # the last /robot/state (None: none received)
    robot_age_s: float  # [s] since the last /robot/state
    execution: str  # the torque-execution check's verdict ("not checked" if off)
    rejects: Mapping[tuple[str, str], int]  # (source, reason) -> count
    uptime_s: float  # [s] since the node started
    topics: Mapping[str, str]  # names of the topics the lines mention: states, command, robot_state


@dataclasses.dataclass(frozen=True)
class Status:
    """One diagnostics status: level, message and key/value lines."""

    level: Level
    message: str
    values: list[tuple[str, str]]


def robot_text(robot: RobotState | None) -> str:
    """The robot's state in words."""
    if robot is None:
        return "not received"
    return ("e-stop pressed" if robot.estop_button == 1 else "stopped" if robot.stopped else "error"
            if robot.error else "enabled" if robot.enabled else "disabled")


def loop_status(s: Snapshot) -> Status:
    """The status of the tracking loop: OK while ACTIVE or IDLE and nothing is missing, else WARN or ERROR."""
    t_states, t_cmd, t_robot = s.topics["states"], s.topics["command"], s.topics["robot_state"]
    level = Level.OK if s.mode in (Mode.ACTIVE, Mode.IDLE) else Level.WARN
    if s.mode == Mode.HOLD and "no re-entry" in s.reason:
        level = Level.ERROR
    values = [("supervisor", s.mode.value), ("supervisor reason", s.reason),
              ("control rate [Hz]", f"{s.steps_per_s:.1f}"), ("nominal rate [Hz]", f"{s.nominal_hz:g}"),
              ("periods without a new state", str(s.missed)), ("holds", str(s.holds)),
              ("commands sent", str(s.commands_sent)),
              ("torque headroom (min over joints, last 1 s)", f"{s.headroom:.3f}")]
    if s.state_publishers > 1 and level == Level.OK:
        level = Level.WARN  # states from several sources cannot be told apart
    values.append((f"publishers of {t_states}", str(s.state_publishers)))
    if s.commanders > 1:
        level = max(level, Level.WARN)
    values.append((f"publishers of {t_cmd}", str(s.commanders)))
    values.append((f"subscribers of {t_cmd}", str(s.command_readers)))
    stale = s.robot is not None and s.robot_age_s > ROBOT_STATE_STALE_S
    values.append((f"robot ({t_robot})", robot_text(s.robot) + (f", last {s.robot_age_s:.1f} s ago" if stale else "")))
    values.append(("torque execution", s.execution))
    problems = []
    if s.command_readers == 0:
        problems.append(f"nobody subscribes to {t_cmd} (robot, bridge or sim not running?)")
    if s.robot is None or stale:
        problems.append(f"no {t_robot} for {s.robot_age_s:.0f} s" if s.robot is not None
                        else f"no {t_robot} received")
    elif not s.robot.ready_for_torque:
        problems.append(f"the robot is {robot_text(s.robot)}")
    message = f"{s.mode.value}: {s.reason}"
    if problems and s.uptime_s > START_GRACE_S:
        level = max(level, Level.ERROR if s.command_readers == 0 or s.robot is None or stale else Level.WARN)
        message += "; " + "; ".join(problems)
    values += [(f"rejected {src}: {why}", str(n)) for (src, why), n in sorted(s.rejects.items())]
    return Status(Level(level), message, values)


def headroom(peak_tau: np.ndarray, limits: np.ndarray, steps: int) -> float:
    """[1] min over joints of 1 - peak |τ| / limit (1.0 when no period stepped)."""
    return float(np.min(1.0 - np.asarray(peak_tau) / np.asarray(limits))) if steps else 1.0


COMMANDER_CLEAR_S = 2.0  # [s] the hold lasts this long after another publisher was last seen


class CommanderWatch:
    """The number of publishers on the command topic: a line to log when it changes, and the cause to hold.

    Another publisher of JointCommand on this arm's topic is another commander (a second controller, a
    replay of a recording with its commands): the robot executes whichever message came last, so a torque
    law tracking against it winds up against commands it does not see (a foreign +20 N·m on S1 had the DAC
    answer −40 N·m). With ``hold`` the controller holds the measured position in POSITION_MODE, the robot's
    own servo, while the count is above 1 and for :data:`COMMANDER_CLEAR_S` after it was last seen above 1:
    a publisher that comes and goes between two samples (0.5 s on, 0.5 s off against a 1 s sample had never
    been seen) keeps the hold once seen.
    """

    def __init__(self, topic: str, hold: bool = True, clear_s: float = COMMANDER_CLEAR_S) -> None:
        """Start with this node's own publisher only."""
        self.topic = topic
        self.hold = bool(hold)
        self.clear_s = float(clear_s)
        self.count = 1
        self.last_other = -float("inf")  # [s] steady time another publisher was last seen

    def update(self, commanders: int, now: float = 0.0) -> tuple[str, str] | None:
        """Take a sample of the count at steady time ``now`` [s]; (level, line) at a change that matters, else None."""
        old, self.count = self.count, commanders
        if commanders > 1:
            self.last_other = now
        if commanders == old:
            return None
        if commanders > 1:
            then = ("holding the measured position in POSITION_MODE until it is gone" if self.hold
                    else "the robot takes whichever command came last")
            return ("warning", f"{commanders} publishers on {self.topic}: another node commands this arm too (a "
                               f"second controller?); {then}")
        if old > 1:
            return ("info", f"this controller is again the only publisher on {self.topic}")
        return None

    def hold_cause(self, now: float = 0.0) -> str | None:
        """The supervisor's reason to hold at ``now`` [s] while another node commands the arm (None: none, no hold)."""
        if not self.hold:
            return None
        if self.count > 1:
            return f"another node publishes on {self.topic} ({self.count} publishers)"
        if 0.0 <= now - self.last_other < self.clear_s:
            return f"another node published on {self.topic} less than {self.clear_s:g} s ago"
        return None


class PeriodStats:
    """Stepped periods and the peak |τ| per joint since the last :meth:`take` (the 1 s diagnostics window)."""

    def __init__(self, t0: float) -> None:
        """An empty window starting at steady time ``t0`` [s]."""
        self._t, self.steps, self.peak_tau = t0, 0, np.zeros(7)  # peak_tau: [N·m] (7,)

    def stepped(self, tau: np.ndarray) -> None:
        """One period that used a new state, with its command ``tau`` [N·m] (7,)."""
        self.steps += 1
        np.maximum(self.peak_tau, np.abs(tau), out=self.peak_tau)

    def take(self, now: float, limits: np.ndarray) -> tuple[float, float]:
        """(steps per second [Hz], torque headroom [1]) of the window ending at ``now``; a new window starts."""
        rate = self.steps / max(now - self._t, 1e-9)
        room = headroom(self.peak_tau, limits, self.steps)
        self._t, self.steps, self.peak_tau = now, 0, np.zeros(7)
        return rate, room


class RateGate:
    """True at most once per ``period_s`` [s] (steady time): a topic published below the control rate."""

    def __init__(self, period_s: float) -> None:
        """Open at the first call."""
        self.period_s = float(period_s)
        self._last = -np.inf

    def due(self, t: float) -> bool:
        """Whether to publish at ``t`` [s] (then the gate closes for one period)."""
        if t - self._last >= self.period_s:
            self._last = t
            return True
        return False
