"""The simulated robot's diagnostics status and its real-time pacing (pure: no ROS).

:class:`RealTimePacer` says how many physics steps are due by the wall clock; :func:`sim_status`
builds the status the sim node publishes on /diagnostics (levels as diagnostic_msgs' OK/WARN bytes).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from baxter_sim.simulator import ArmSimulator

MAX_CATCH_UP_STEPS = 200  # behind by more (suspended, overloaded): skip ahead instead of racing
MIN_RATE_SHARE = 0.9  # below this share of the wanted physics rate (real time) the status is WARN
OK, WARN = 0, 1  # diagnostic_msgs/DiagnosticStatus levels


class RealTimePacer:
    """Physics steps due by the wall clock since ``wall0`` [s] (steady time), at most MAX_CATCH_UP_STEPS at once."""

    def __init__(self, dt: float, wall0: float) -> None:
        """No step taken at ``wall0``."""
        self.dt, self.wall0, self.steps = float(dt), float(wall0), 0

    def due(self, now: float) -> int:
        """Steps to run now; steps beyond MAX_CATCH_UP_STEPS behind are skipped (counted, not run)."""
        todo = int((now - self.wall0) / self.dt) - self.steps
        if todo > MAX_CATCH_UP_STEPS:
            self.steps += todo - MAX_CATCH_UP_STEPS
            todo = MAX_CATCH_UP_STEPS
        return max(todo, 0)

    def ran(self, n: int) -> None:
        """``n`` steps were run."""
        self.steps += n


@dataclasses.dataclass
class Window:
    """The counters at the start of a diagnostics window."""

    wall: float  # [s] steady time
    steps: int
    sim_time: float  # [s]
    publishes: int


@dataclasses.dataclass(frozen=True)
class SimStatus:
    """Level, message and key/value lines of one status."""

    level: int
    message: str
    values: dict[str, str]


def gravity_compensation_text(sim: ArmSimulator) -> str:
    """'on', 'off' or 'suppressed' (on, but suppressed within the robot's timeout)."""
    if not sim.gravity_compensation and sim.settings.gravity_compensation:
        return "suppressed"
    return "on" if sim.settings.gravity_compensation else "off"


def sim_status(sim: ArmSimulator, start: Window, now: Window, lockstep: bool, timing_mode: str, received: int,
               rejects: Mapping[tuple[str, str], int], command_topic: str) -> SimStatus:
    """The sim's status over the window ``start`` → ``now``: rates over it, counts since start."""
    span = max(now.wall - start.wall, 1e-9)
    rate = (now.steps - start.steps) / span  # [steps/s]
    want = 1.0 / sim.backend.dt
    rejected_cmd = sum(n for (src, _), n in rejects.items() if src == command_topic)
    values = {
        "timing mode": timing_mode,
        "physics rate [steps/s]": f"{rate:.1f}",
        "physics rate wanted [steps/s]": f"{want:g}" if not lockstep else "paced by commands (lockstep)",
        "real-time factor": f"{(now.sim_time - start.sim_time) / span:.3f}",
        "state rate [msg/s]": f"{(now.publishes - start.publishes) / span:.1f}",
        "sim time [s]": f"{sim.time:.3f}",
        "enabled": str(bool(sim.enabled)).lower(),
        "mode": sim.mode,
        "stopped": str(bool(sim.stopped)).lower(),
        "e-stop button": {0: "unpressed", 1: "pressed", 3: "released"}.get(int(sim.estop_button), "unknown"),
        "bridge_safe_cmd (torques executed as velocities)": str(bool(sim.settings.bridge_safe_cmd)).lower(),
        "gravity compensation": gravity_compensation_text(sim),
        "commands received": str(received),
        "commands accepted": str(received - rejected_cmd),
        "commands rejected": str(rejected_cmd),
        "command timeouts": str(sim.timeouts),
        "command timeout [s]": f"{sim.command_timeout_s:g}",
        "steps with motor torque at its limit": str(sim.saturated_steps),
    }
    for (source, reason), n in sorted(rejects.items()):
        values[f"rejected {source}: {reason}"] = str(n)
    level, message = OK, "ok"
    if not lockstep and rate < MIN_RATE_SHARE * want:
        level, message = WARN, f"physics behind real time: {rate:.0f} of {want:g} steps/s"
    elif sim.stopped:
        level, message = WARN, "stopped (set_super_stop or e-stop): reset, then enable"
    elif not sim.enabled:
        message = "disabled: commands are ignored"
    return SimStatus(level, message, values)
