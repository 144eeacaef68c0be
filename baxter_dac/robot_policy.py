"""The controller's side of Baxter's robot interface: bring-up, state reactions and exit (pure: no ROS).

Conventions of Rethink's own torque-mode code, each behind a parameter with the robot's default:

* enable: ``RobotEnable.enable()`` resets a stopped robot first and refuses while the e-stop is pressed
  (baxter_interface ``robot_enable.py``); the request is repeated until ``/robot/state`` says enabled;
* ``suppress_cuff_interaction`` with every torque command (baxter_examples ``joint_torque_springs.py``
  publishes it each cycle: a hand on the cuff otherwise switches the arm to zero-g);
* ``/robot/joint_state_publish_rate`` raised to the control rate above 100 Hz and set back to 100 Hz on
  exit (baxter_examples ``joint_velocity_wobbler.py``: 500 at start, "100Hz default" at exit);
* the command timeout the controller set is set back to the robot's 0.2 s on exit (baxter_interface
  ``limb.py``: ``exit_control_mode(timeout=0.2)``);
* disable on exit only when this controller enabled a robot that was not enabled before (every
  baxter_examples ``clean_shutdown``).

Every ``/robot/state`` is turned into the cause the loop holds for (or None): disabled, stopped,
error, e-stop pressed. Requests that the bridge may drop (it creates ROS 1 publishers on demand,
polling once a second: baxter_common_ros2 ``topic_poller.cpp``) are repeated by :meth:`RobotPolicy.due`.
"""

from __future__ import annotations

import dataclasses
import enum

ESTOP_BUTTON_PRESSED = 1  # baxter_core_msgs/AssemblyState
ESTOP_SOURCES = {0: "none", 1: "user", 2: "unknown", 3: "fault", 4: "brain"}
ENABLE_TIMEOUT_S = 5.0  # [s] enable (and reset) requests are repeated this long once the robot listens
RESEND_PERIOD_S = 1.0  # [s] settings the bridge may drop are sent again this often, until the exit
DEFAULT_STATE_RATE_HZ = 100  # the robot's joint-state rate
DEFAULT_COMMAND_TIMEOUT_S = 0.2  # [s] the robot's command timeout


@dataclasses.dataclass(frozen=True)
class RobotState:
    """The fields of ``baxter_core_msgs/AssemblyState`` the controller acts on."""

    enabled: bool
    stopped: bool = False
    error: bool = False
    estop_button: int = 0
    estop_source: int = 0

    @property
    def ready_for_torque(self) -> bool:
        """Enabled, not stopped, no error, e-stop not pressed."""
        return self.enabled and not self.stopped and not self.error and self.estop_button != ESTOP_BUTTON_PRESSED


def hold_cause(state: RobotState | None) -> str | None:
    """The reason the loop holds for under ``state`` (None: none; no state yet is not a cause by itself)."""
    if state is None or state.ready_for_torque:
        return None
    if state.estop_button == ESTOP_BUTTON_PRESSED:
        return (f"the robot's e-stop is pressed (source {ESTOP_SOURCES.get(state.estop_source, state.estop_source)})"
                ": release it, reset and enable the robot")
    if state.stopped:
        return ("the robot is stopped (source "
                f"{ESTOP_SOURCES.get(state.estop_source, state.estop_source)}): reset and enable it")
    if state.error:
        return "the robot reports an error: reset and enable it"
    return "the robot reports disabled: enable it"


class Action(enum.Enum):
    """A request to the robot."""

    RESET = "reset"  # /robot/set_super_reset
    ENABLE = "enable"  # /robot/set_super_enable true
    DISABLE = "disable"  # /robot/set_super_enable false
    COMMAND_TIMEOUT = "command timeout"  # .../joint_command_timeout [s]
    STATE_RATE = "joint state rate"  # /robot/joint_state_publish_rate [Hz]


@dataclasses.dataclass(frozen=True)
class Request:
    """One request: what (None: only a line to log), the value (seconds, Hz, or None), a line to log ('': none)."""

    action: Action | None
    value: float | None = None
    text: str = ""
    error: bool = False  # the line is an error


class RobotPolicy:
    """What to ask of the robot, when.

    Args:
        enable_on_start: enable the robot (resetting it first when stopped).
        command_timeout_s: [s] set the robot's command timeout to this (0: leave it).
        state_rate_hz: [Hz] set the robot's joint-state rate to this (0: leave it).
        restore_on_exit: on exit, set back what was set and disable the robot if this enabled it.

    """

    def __init__(self, enable_on_start: bool, command_timeout_s: float, state_rate_hz: int,
                 restore_on_exit: bool) -> None:
        """Nothing sent yet."""
        self.enable_on_start = bool(enable_on_start)
        self.command_timeout_s = float(command_timeout_s)
        self.state_rate_hz = int(state_rate_hz)
        self.restore_on_exit = bool(restore_on_exit)
        self.state: RobotState | None = None
        self.was_enabled: bool | None = None  # at the first /robot/state
        self.enabled_by_us = False
        self._enable_deadline: float | None = None
        self._enable_done = not self.enable_on_start
        self._last_resend = -float("inf")
        self._sent_enable_blind = False  # an enable request went out before any /robot/state
        self._reported: set[str] = set()

    def on_state(self, state: RobotState) -> None:
        """A ``/robot/state`` arrived.

        When an enable request went out before any state was seen, the robot is taken as not enabled before
        (so it is disabled again on exit): the conservative side of not knowing.
        """
        if self.was_enabled is None:
            self.was_enabled = state.enabled and not self._sent_enable_blind
            if state.enabled and self._sent_enable_blind:
                self.enabled_by_us = True
        if self.state is not None and not self.state.enabled and state.enabled and not self._enable_done:
            self.enabled_by_us = not bool(self.was_enabled)
        self.state = state

    def _once(self, key: str, text: str) -> str:
        if key in self._reported:
            return ""
        self._reported.add(key)
        return text

    def due(self, now: float, listening: bool) -> list[Request]:
        """The requests to send at steady time ``now`` [s]; ``listening``: the robot subscribes to them."""
        if not listening:
            return []
        out: list[Request] = []
        if not self._enable_done:
            if self._enable_deadline is None:
                self._enable_deadline = now + ENABLE_TIMEOUT_S
            st = self.state
            if st is not None and st.ready_for_torque:
                self._enable_done = True
                if st.enabled and not self.was_enabled:
                    self.enabled_by_us = True
                out.append(_log("robot bring-up: the robot reports enabled"))
            elif now > self._enable_deadline:
                self._enable_done = True
                out.append(_log(f"robot bring-up: not enabled after {ENABLE_TIMEOUT_S:g} s of requests (is "
                                 "/robot/state published? e-stop released?)", error=True))
            elif st is not None and st.estop_button == ESTOP_BUTTON_PRESSED:
                line = self._once("estop", "robot bring-up: the e-stop is pressed; release it (the controller resets "
                                           "and enables the robot when it is)")
                if line:
                    out.append(_log(line, error=True))
            elif st is not None and (st.stopped or st.error):
                out.append(Request(Action.RESET, None, self._once("reset", "robot bring-up: the robot is stopped: "
                                                                           "resetting it before enabling")))
            else:
                if st is None:
                    self._sent_enable_blind = True
                out.append(Request(Action.ENABLE, None, self._once("enable", "robot bring-up: enabling the robot")))
        if now - self._last_resend >= RESEND_PERIOD_S:
            self._last_resend = now
            if self.command_timeout_s > 0:
                out.append(Request(Action.COMMAND_TIMEOUT, self.command_timeout_s, self._once(
                    "timeout", f"robot bring-up: joint_command_timeout {self.command_timeout_s:g} s")))
            if self.state_rate_hz > 0:
                out.append(Request(Action.STATE_RATE, float(self.state_rate_hz), self._once(
                    "rate", f"robot bring-up: joint_state_publish_rate {self.state_rate_hz} Hz")))
        return out

    def on_exit(self) -> list[Request]:
        """What to set back when the controller stops (after its last POSITION_MODE hold)."""
        if not self.restore_on_exit:
            return []
        out = []
        if self.command_timeout_s > 0:
            out.append(Request(Action.COMMAND_TIMEOUT, DEFAULT_COMMAND_TIMEOUT_S,
                               f"joint_command_timeout set back to the robot's {DEFAULT_COMMAND_TIMEOUT_S:g} s"))
        if self.state_rate_hz > 0:
            out.append(Request(Action.STATE_RATE, float(DEFAULT_STATE_RATE_HZ),
                               f"joint_state_publish_rate set back to {DEFAULT_STATE_RATE_HZ} Hz"))
        if self.enabled_by_us:
            out.append(Request(Action.DISABLE, None, "disabling the robot (this controller enabled it)"))
        return out


def _log(text: str, error: bool = False) -> Request:
    """Only a line to log."""
    return Request(None, None, text, error)


def default_state_rate(control_rate_hz: float) -> int:
    """The joint-state rate to ask for: the control rate above the robot's 100 Hz, else 0 (leave it)."""
    return int(round(control_rate_hz)) if control_rate_hz > DEFAULT_STATE_RATE_HZ else 0
