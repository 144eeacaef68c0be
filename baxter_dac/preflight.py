"""The checklist of ``baxter-dac check-robot``: what must hold before torques are sent (pure: no ROS).

:func:`checklist` turns what the preflight node observed (:class:`Observed`) into :class:`Check` rows
with ✓/✗, the figure seen and, for a ✗, what to do. :func:`classify_probe` judges the optional probe:
a small torque on S0 for at most :data:`PROBE_S` with the robot's gravity compensation on, then a
position hold. In torque mode 2 N·m on S0 (inertia above 1 kg·m² over the workspace) cannot reach
:data:`PROBE_SPEED_SHARE` of the command's number in rad/s within that time; a robot that turns it
into a velocity command (baxter_bridge built with SAFE_CMD) reaches it in a few tens of ms.
"""

from __future__ import annotations

import dataclasses
import enum
import math

from baxter_model.errors import ConfigError
from baxter_model.joints import JOINT_NAMES

PROBE_TORQUE_NM = 2.0  # [N·m] on S0 (S0 rotates the arm about the vertical: no gravity load)
PROBE_S = 0.25  # [s] longest probe
PROBE_STOP_RAD = 0.03  # [rad] the probe ends early once S0 moved this far
PROBE_SPEED_SHARE = 0.4  # of the command's number in rad/s (clipped to S0's limit: 0.6 rad/s): velocity mode only
#: (torque mode reaches at most √(2·2 N·m/1 kg·m²·0.03 rad) ≈ 0.35 rad/s by the probe's stop; a velocity loop of
#: 60 ms time constant is at 0.83 rad/s there)
PROBE_MIN_MOTION_RAD = 2e-4  # [rad] less than this: the arm did not respond at all
MIN_STATE_RATE_HZ = 50.0  # [Hz] joint states slower than this cannot carry the control loop
LISTEN_RANGE_S = (0.5, 600.0)  # [s] the watch: shorter cannot tell 40 Hz from 50 Hz; longer is a mistake
ESTOP_PRESSED = 1


@dataclasses.dataclass
class Observed:
    """What the preflight saw on the robot's interface within its time."""

    robot_state: dict | None = None  # AssemblyState fields (enabled, stopped, error, estop_button, estop_source)
    states: int = 0  # /robot/joint_states messages
    state_span_s: float = 0.0  # [s] between the first and the last
    state_rate_hz: float | None = None  # [Hz] over the watch, stamps and arrivals (state_rate; None: states / span)
    missing_joints: list[str] = dataclasses.field(default_factory=list)
    velocities: bool = True  # every state had a velocity per name
    positions: bool = True
    command_subscribers: int = 0  # on the joint command topic
    command_publishers: int = 0  # others commanding the arm (this preflight publishes only with --probe)
    clock_publishers: int = 0
    clock_advanced: bool = False
    probe: ProbeResult | None = None


class Probe(enum.Enum):
    """How the arm answered the probe."""

    TORQUE = "executed as a torque"
    VELOCITY = "executed as a velocity (the bridge's SAFE_CMD conversion)"
    NONE = "no response"
    SKIPPED = "not run"


@dataclasses.dataclass(frozen=True)
class ProbeResult:
    """The probe's verdict, S0's peak speed [rad/s] and motion [rad], and the command's number."""

    verdict: Probe
    peak_speed: float = 0.0
    moved: float = 0.0
    command: float = PROBE_TORQUE_NM
    reason: str = ""


@dataclasses.dataclass(frozen=True)
class Check:
    """One row: ``ok``, the item, what was seen, and what to do when it is not ok."""

    ok: bool
    item: str
    seen: str
    fix: str = ""

    def line(self) -> str:
        """The printed row."""
        mark = "✓" if self.ok else "✗"
        out = f"{mark} {self.item}: {self.seen}"
        return out if self.ok or not self.fix else f"{out}\n    → {self.fix}"


def classify_probe(peak_speed: float, moved: float, command: float, speed_limit: float) -> Probe:
    """The probe's verdict from S0's peak speed [rad/s] and motion [rad] under ``command`` [N·m]."""
    if moved < PROBE_MIN_MOTION_RAD and peak_speed < PROBE_SPEED_SHARE * 0.1:
        return Probe.NONE
    if peak_speed >= PROBE_SPEED_SHARE * min(abs(command), speed_limit):
        return Probe.VELOCITY
    return Probe.TORQUE


def listen_seconds(value: float) -> float:
    """``--listen`` checked: finite seconds within :data:`LISTEN_RANGE_S` (raises ConfigError)."""
    lo, hi = LISTEN_RANGE_S
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ConfigError(f"--listen: expected seconds in [{lo:g}, {hi:g}], got {value:g}")
    return float(value)


def stamp_rate(stamps: list[float]) -> float | None:
    """[Hz] the rate of a stream from its stamps [s] in arrival order (None: fewer than 2 distinct stamps).

    The states' own stamps, not their arrival: the states queued while the subscription was being matched
    arrive in a burst, and counting arrivals over a short watch had taken a 40 Hz stream for 51–70 Hz.
    A stamp that is not newer than the newest so far (a repeat, a second publisher) is not counted.
    """
    newest, first, n = -math.inf, None, 0
    for t in stamps:
        if t > newest:
            newest, n = t, n + 1
            first = t if first is None else first
    if n < 2:
        return None
    return (n - 1) / (newest - first)


def state_rate(stamps: list[float], arrivals: list[float]) -> float:
    """[Hz] the joint states' rate over the watch: the lower of their stamps' rate and their arrivals' (0: < 2).

    Neither alone can be trusted: arrivals come in a burst after the subscription is matched, and stamps can
    advance slower than the wall clock (a 30 Hz stream stamped at half speed read as 60 Hz).
    """
    by_stamp = stamp_rate(stamps)
    by_arrival = stamp_rate(arrivals)  # steady times only increase: the count over the span
    if by_stamp is None or by_arrival is None:
        return 0.0
    return min(by_stamp, by_arrival)


def checklist(obs: Observed, topics: dict[str, str], probe_asked: bool) -> list[Check]:
    """The rows for ``obs``; ``topics`` names the robot's topics (state, joint_states, command, clock)."""
    rows: list[Check] = []
    st = obs.robot_state
    if st is None:
        rows.append(Check(False, f"robot state ({topics['state']})", "none received",
                          "start the robot and the bridge (or the sim); check ROS_DOMAIN_ID and "
                          "ROS_AUTOMATIC_DISCOVERY_RANGE match theirs"))
    elif st["estop_button"] == ESTOP_PRESSED:
        rows.append(Check(False, f"robot state ({topics['state']})", "e-stop pressed",
                          "release the e-stop, then reset and enable (baxter-dac check-robot again)"))
    elif st["stopped"] or st["error"]:
        rows.append(Check(False, f"robot state ({topics['state']})", "stopped" if st["stopped"] else "error",
                          "reset the robot (/robot/set_super_reset), then enable it (/robot/set_super_enable true, "
                          "or the controller's robot.enable_on_start)"))
    elif not st["enabled"]:
        rows.append(Check(False, f"robot state ({topics['state']})", "disabled",
                          "enable it: /robot/set_super_enable true (or start the controller with "
                          "robot.enable_on_start:=true)"))
    else:
        rows.append(Check(True, f"robot state ({topics['state']})", "enabled, not stopped, e-stop released"))
    if obs.states == 0:
        rows.append(Check(False, f"joint states ({topics['joint_states']})", "none received",
                          "the robot or the bridge does not publish them here (is the bridge running?)"))
    else:
        if obs.state_rate_hz is not None:
            rate = obs.state_rate_hz
        else:
            rate = (obs.states - 1) / obs.state_span_s if obs.state_span_s > 0 else 0.0
        bad = []
        if obs.missing_joints:
            bad.append(f"missing {obs.missing_joints}")
        if not obs.positions:
            bad.append("positions missing")
        if not obs.velocities:
            bad.append("velocities missing (the controller needs one per joint)")
        seen = f"{len(JOINT_NAMES)} arm joints with positions and velocities at {rate:.0f} Hz"
        if bad:
            rows.append(Check(False, f"joint states ({topics['joint_states']})", "; ".join(bad),
                              "the controller needs every right-arm joint with a position and a velocity"))
        elif rate < MIN_STATE_RATE_HZ:
            rows.append(Check(False, f"joint states ({topics['joint_states']})", f"{rate:.0f} Hz",
                              f"at least {MIN_STATE_RATE_HZ:g} Hz are needed (the robot publishes 100 Hz; "
                              "/robot/joint_state_publish_rate raises it)"))
        else:
            rows.append(Check(True, f"joint states ({topics['joint_states']})", seen))
    if obs.command_subscribers < 1:
        rows.append(Check(False, f"command topic ({topics['command']})", "nobody subscribes",
                          "the bridge creates it on demand when a publisher appears; is the bridge (or the sim) "
                          "running?" if not probe_asked else "is the bridge (or the sim) running?"))
    else:
        rows.append(Check(True, f"command topic ({topics['command']})", f"{obs.command_subscribers} subscriber(s)"))
    if obs.command_publishers > 0:
        rows.append(Check(False, "other commanders", f"{obs.command_publishers} publisher(s) already command the arm",
                          "stop the other controller first (the robot takes whichever command came last)"))
    if obs.clock_publishers == 0:
        rows.append(Check(True, f"clock ({topics['clock']})", "no /clock: wall time (the real robot)"))
    elif obs.clock_advanced:
        rows.append(Check(True, f"clock ({topics['clock']})", "simulated time, advancing (use_sim_time:=true)"))
    else:
        rows.append(Check(False, f"clock ({topics['clock']})", "published but not advancing",
                          "the simulator is paused or in lockstep waiting for commands; start the controller "
                          "with use_sim_time:=true"))
    if probe_asked:
        p = obs.probe
        if p is None or p.verdict == Probe.SKIPPED:
            why = p.reason if p else "checks above failed"
            rows.append(Check(False, "torque execution (probe)", f"not run: {why}", "fix the rows above first"))
        elif p.verdict == Probe.TORQUE:
            rows.append(Check(True, "torque execution (probe)",
                              f"{p.command:g} N·m on S0: {p.moved * 1e3:.1f} mrad, peak {p.peak_speed:.3f} rad/s "
                              "(as a torque)"))
        elif p.verdict == Probe.VELOCITY:
            rows.append(Check(False, "torque execution (probe)",
                              f"{p.command:g} N·m on S0 drove it at {p.peak_speed:.2f} rad/s: executed as a velocity",
                              "commands are not executed as torques: is baxter_bridge built with SAFE_CMD? rebuild "
                              "it with -DSAFE_CMD=OFF (docs/real_robot.md)"))
        else:
            rows.append(Check(False, "torque execution (probe)", f"{p.command:g} N·m on S0 moved nothing",
                              "the robot ignores torque commands: enabled? another node commanding it?"))
    return rows
