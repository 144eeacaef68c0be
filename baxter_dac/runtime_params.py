"""Which run-time parameter changes the controller accepts, and what they change (pure: no ROS).

Gains (``dac.*`` / ``pid.*``) of the running law only, each judged by the one gain-change rule
(:class:`baxter_dac.gain_policy.GainPolicy`); ``controller.torque_limits`` may be lowered, never raised
above its start value; a few loop settings (``LIVE``) take effect at once, but
``suppress_gravity_compensation`` not while torque is commanded (ACTIVE, RECOVERING: switching the robot's
gravity compensation under a torque law changes each joint's torque by g(q) at once, about 40 N·m on S1,
and drops or lifts the arm until the law catches it), and turning it on only in IDLE: set in HOLD, the
rate-limited re-entry met the whole gravity load and fell into a velocity HOLD every 0.6 s. Turning it off
in HOLD is taken (the re-entry starts the law afresh with the robot's compensation). The ROS shell refuses a set
with the verdict's text (it goes back to ``ros2 param set``) and applies an accepted plan.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np

from baxter_dac.gain_policy import GainPolicy
from baxter_dac.scenario import Scenario

#: Non-gain parameters the controller applies at run time.
LIVE = ("state_timeout_s", "suppress_gravity_compensation", "reset_on_new_trajectory", "controller.torque_limits",
        "robot.hold_on_exit")


class Change(enum.Enum):
    """The verdict on one parameter set."""

    ACCEPTED = "accepted"
    OTHER_CONTROLLER = "gain of another controller"
    LIMIT_RAISED = "torque limit raised"
    WHILE_TORQUE = "changed while torque is commanded"
    GAIN_REFUSED = "gain change refused"


@dataclasses.dataclass(frozen=True)
class ChangePlan:
    """An accepted set (``verdict`` ACCEPTED) with what to apply, or a refusal with its text."""

    verdict: Change
    text: str = ""
    live: Mapping[str, object] = dataclasses.field(default_factory=dict)
    gains: Mapping[str, object] = dataclasses.field(default_factory=dict)  # parameter name -> value
    new_gains: object = None  # the law's gains dataclass after the change (None: no gain changed)
    scenario: Scenario | None = None  # the scenario with the new gains (None: unchanged)

    @property
    def accepted(self) -> bool:
        """Whether the set is accepted."""
        return self.verdict is Change.ACCEPTED


def plan_changes(changes: Mapping[str, object], kind: str, scenario: Scenario, current_gains: object,
                 max_limits: np.ndarray, policy: GainPolicy, now: float, *, torque_mode: bool = False,
                 suppress_gravity: bool = False, idle: bool = True) -> ChangePlan:
    """Judge one parameter set (values already checked against their declarations).

    Args:
        changes: parameter name -> new value.
        kind: the running controller's type (``controller.type``).
        scenario: the scenario in force.
        current_gains: the law's gains dataclass in force.
        max_limits: [N·m] (7,) the torque limits at start (the ceiling).
        policy: the gain-change rule.
        now: [s] steady time (the rule's interval).
        torque_mode: the loop commands torque now (ACTIVE or RECOVERING).
        suppress_gravity: ``suppress_gravity_compensation`` in force.
        idle: the loop is IDLE (no trajectory: the next torque is a first activation).

    """
    live = {k: v for k, v in changes.items() if k in LIVE}
    key = "suppress_gravity_compensation"
    if key in live and bool(live[key]) != bool(suppress_gravity):
        if torque_mode:
            return ChangePlan(Change.WHILE_TORQUE,
                              f"{key}: not changed while the arm is under torque control (the robot's gravity "
                              "compensation would change each joint's torque by g(q) at once); change it while no "
                              "trajectory runs (IDLE) or in HOLD")
        if live[key] and not idle:
            return ChangePlan(Change.WHILE_TORQUE,
                              f"{key}: not turned on during a trajectory (HOLD: the re-entry would meet the whole "
                              "gravity load at once); turn it on in IDLE, before the first trajectory, or start "
                              "the controller with it")
    gains = {k: v for k, v in changes.items() if k not in LIVE}
    for name in gains:
        if name.split(".", 1)[0] != kind:
            return ChangePlan(Change.OTHER_CONTROLLER,
                              f"{name}: the running controller is '{kind}', whose gains these are not")
    if "controller.torque_limits" in live:
        lim = np.asarray(live["controller.torque_limits"], dtype=float)
        if np.any(lim > max_limits):
            j = int(np.argmax(lim - max_limits))
            return ChangePlan(Change.LIMIT_RAISED,
                              f"controller.torque_limits[{j}]: {lim[j]:g} N·m is above the start value "
                              f"{max_limits[j]:g} N·m (it may only be lowered at run time)")
    if not gains:
        return ChangePlan(Change.ACCEPTED, live=live)
    scen = Scenario.from_params({**scenario.params, **gains})
    new = scen.dac_gains() if kind == "dac" else scen.pid_gains()
    names = [k.split(".", 1)[1] for k in gains]
    verdict = policy.judge(dataclasses.asdict(current_gains), {n: getattr(new, n) for n in names}, now)
    if not verdict.ok:
        return ChangePlan(Change.GAIN_REFUSED, verdict.text)
    return ChangePlan(Change.ACCEPTED, live=live, gains=gains, new_gains=new, scenario=scen)


def apply_plan(plan: ChangePlan, ctrl: object, loop: object, policy: GainPolicy, now: float) -> None:
    """Apply an accepted plan to the law and the loop (the gains, the torque limits, the state timeout).

    Raises:
        ConfigError: the law refuses the new gains (nothing is changed then).

    """
    if plan.new_gains is not None:
        ctrl.set_gains(plan.new_gains)
        policy.accepted(now)
    live = plan.live
    if "controller.torque_limits" in live:
        ctrl.set_torque_limits(np.asarray(live["controller.torque_limits"], dtype=float))
        if loop.execution is not None:
            loop.execution.torque_limits = ctrl.torque_limits.copy()
    if "state_timeout_s" in live:
        loop.cfg = dataclasses.replace(loop.cfg, state_timeout_s=float(live["state_timeout_s"]))
