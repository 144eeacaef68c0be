"""Tests of baxter_dac.runtime_params: which run-time parameter sets the controller accepts."""

from __future__ import annotations

import numpy as np

from baxter_dac.assembly import make_controller
from baxter_dac.gain_policy import GainPolicy
from baxter_dac.loop import LoopConfig, TrackingLoop
from baxter_dac.runtime_params import Change, apply_plan, plan_changes
from baxter_dac.scenario import Scenario

LIMITS = np.array([50.0, 50, 50, 50, 15, 15, 15])


def _setup() -> tuple:
    scen = Scenario.load()
    ctrl = make_controller("dac", scen)
    policy = GainPolicy.of(ctrl.gains, 2.0, 0.0)
    return scen, ctrl, policy


def test_a_gain_of_another_controller_is_refused() -> None:
    """pid.kp while the DAC runs: OTHER_CONTROLLER, naming the running controller."""
    scen, ctrl, policy = _setup()
    plan = plan_changes({"pid.kp": [1.0] * 7}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert plan.verdict is Change.OTHER_CONTROLLER and "'dac'" in plan.text


def test_torque_limits_may_be_lowered_and_not_raised_by_any_amount() -> None:
    """The start limits themselves and lower ones are accepted; 1e-9 N·m above on one joint is refused."""
    scen, ctrl, policy = _setup()
    assert plan_changes({"controller.torque_limits": list(LIMITS)}, "dac", scen, ctrl.gains, LIMITS, policy,
                        0.0).accepted
    above = LIMITS.copy()
    above[4] += 1e-9
    plan = plan_changes({"controller.torque_limits": list(above)}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert plan.verdict is Change.LIMIT_RAISED and "torque_limits[4]" in plan.text


def test_a_gain_change_goes_through_the_gain_policy() -> None:
    """alpha1 ×2 is accepted (new gains in the plan); ×2.01 is refused with the policy's text."""
    scen, ctrl, policy = _setup()
    a1 = np.asarray(ctrl.gains.alpha1)
    ok = plan_changes({"dac.alpha1": list(a1 * 2.0)}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert ok.accepted and np.allclose(ok.new_gains.alpha1, a1 * 2.0) and ok.scenario is not None
    bad = plan_changes({"dac.alpha1": list(a1 * 2.01)}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert bad.verdict is Change.GAIN_REFUSED and "alpha1[0]" in bad.text


def test_an_applied_plan_changes_the_law_and_the_loop() -> None:
    """Applying gains, lower limits and a state timeout sets them on the law and the loop's config."""
    scen, ctrl, policy = _setup()
    loop = TrackingLoop(ctrl, LoopConfig.from_values(scen.params))
    a1 = np.asarray(ctrl.gains.alpha1)
    plan = plan_changes({"dac.alpha1": list(a1 * 1.5), "controller.torque_limits": list(LIMITS / 2),
                         "state_timeout_s": 0.08}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    apply_plan(plan, ctrl, loop, policy, 0.0)
    assert np.allclose(ctrl.gains.alpha1, a1 * 1.5)
    assert np.allclose(ctrl.torque_limits, LIMITS / 2)
    assert loop.cfg.state_timeout_s == 0.08


def test_a_plan_carries_what_to_apply_and_the_execution_check_gets_the_new_limits() -> None:
    """A plan keeps the live values and gain parameters; applied lower limits reach the execution check too."""
    scen, ctrl, policy = _setup()
    loop = TrackingLoop(ctrl, LoopConfig.from_values(scen.params))
    assert loop.execution is not None
    a1 = list(np.asarray(ctrl.gains.alpha1) * 1.5)
    changes = {"dac.alpha1": a1, "controller.torque_limits": list(LIMITS / 2)}
    plan = plan_changes(changes, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert plan.live == {"controller.torque_limits": list(LIMITS / 2)} and plan.gains == {"dac.alpha1": a1}
    only_live = plan_changes({"state_timeout_s": 0.08}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert only_live.accepted and only_live.live == {"state_timeout_s": 0.08} and only_live.new_gains is None
    apply_plan(plan, ctrl, loop, policy, 0.0)
    assert np.allclose(loop.execution.torque_limits, LIMITS / 2)


def test_a_pid_gain_change_is_judged_on_the_pid_gains() -> None:
    """With the PID running, pid.kp ×1.5 is accepted and its new gains are the PID's."""
    scen = Scenario.load(None, {"controller.type": "pid"})
    ctrl = make_controller("pid", scen)
    policy = GainPolicy.of(ctrl.gains, 2.0, 0.0)
    kp = np.asarray(ctrl.gains.kp)
    plan = plan_changes({"pid.kp": list(kp * 1.5)}, "pid", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert plan.accepted and np.allclose(plan.new_gains.kp, kp * 1.5)


def test_gravity_compensation_changes_only_while_no_torque_is_commanded() -> None:
    """suppress_gravity_compensation: refused in torque mode when it changes; same value or IDLE/HOLD accepted."""
    scen, ctrl, policy = _setup()

    def plan(value: bool, torque_mode: bool, now_value: bool) -> object:
        return plan_changes({"suppress_gravity_compensation": value}, "dac", scen, ctrl.gains, LIMITS, policy,
                            0.0, torque_mode=torque_mode, suppress_gravity=now_value)

    for value in (True, False):
        refused = plan(value, True, not value)
        assert refused.verdict is Change.WHILE_TORQUE and not refused.accepted
        assert refused.text == (
            "suppress_gravity_compensation: not changed while the arm is under torque control (the robot's "
            "gravity compensation would change each joint's torque by g(q) at once); change it while no "
            "trajectory runs (IDLE) or in HOLD")
        assert plan(value, True, value).accepted  # the value in force, set again
        ok = plan(value, False, not value)
        assert ok.accepted and ok.live == {"suppress_gravity_compensation": value}
    other = plan_changes({"state_timeout_s": 0.1}, "dac", scen, ctrl.gains, LIMITS, policy, 0.0, torque_mode=True)
    assert other.accepted  # the rule is this parameter's only


def test_gravity_compensation_defaults_are_no_torque_and_not_suppressed() -> None:
    """Without the keywords a change is accepted (no torque); torque_mode alone judges against 'not suppressed'."""
    scen, ctrl, policy = _setup()
    args = ("dac", scen, ctrl.gains, LIMITS, policy, 0.0)
    assert plan_changes({"suppress_gravity_compensation": True}, *args).accepted
    assert plan_changes({"suppress_gravity_compensation": False}, *args, torque_mode=True).accepted
    assert plan_changes({"suppress_gravity_compensation": True}, *args, torque_mode=True).verdict is Change.WHILE_TORQUE


def test_gravity_compensation_is_turned_on_only_in_idle_and_off_in_hold_too() -> None:
    """Out of torque mode: True needs IDLE (refused in HOLD with the reason); False is taken in IDLE and HOLD."""
    scen, ctrl, policy = _setup()
    args = ("dac", scen, ctrl.gains, LIMITS, policy, 0.0)

    def plan(value: bool, idle: bool) -> object:
        return plan_changes({"suppress_gravity_compensation": value}, *args, torque_mode=False,
                            suppress_gravity=not value, idle=idle)

    on_in_hold = plan(True, False)
    assert on_in_hold.verdict is Change.WHILE_TORQUE and on_in_hold.text == (
        "suppress_gravity_compensation: not turned on during a trajectory (HOLD: the re-entry would meet the whole "
        "gravity load at once); turn it on in IDLE, before the first trajectory, or start the controller with it")
    assert plan(True, True).accepted
    assert plan(False, False).accepted and plan(False, True).accepted
    same = plan_changes({"suppress_gravity_compensation": True}, *args, suppress_gravity=True, idle=False)
    assert same.accepted  # the value in force, set again in HOLD
