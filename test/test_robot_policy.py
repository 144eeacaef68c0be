"""Tests of the controller's robot conventions: bring-up, hold causes and the exit."""

from __future__ import annotations

from baxter_dac.robot_policy import (
    DEFAULT_COMMAND_TIMEOUT_S,
    DEFAULT_STATE_RATE_HZ,
    ENABLE_TIMEOUT_S,
    Action,
    RobotPolicy,
    RobotState,
    default_state_rate,
    hold_cause,
)


def _actions(reqs: list) -> list:
    return [r.action for r in reqs if r.action is not None]


def test_hold_causes_name_each_robot_state() -> None:
    """Enabled: none; disabled, stopped, error and e-stop each name themselves and what to do."""
    assert hold_cause(RobotState(True)) is None and hold_cause(None) is None
    assert "disabled" in hold_cause(RobotState(False))
    assert "stopped" in hold_cause(RobotState(False, stopped=True, estop_source=2))
    assert "error" in hold_cause(RobotState(True, error=True))
    assert "e-stop is pressed (source user)" in hold_cause(RobotState(False, True, estop_button=1, estop_source=1))


def test_a_stopped_robot_is_reset_before_it_is_enabled() -> None:
    """Stopped: RESET first; once clear: ENABLE; once enabled: done, and enabled_by_us."""
    pol = RobotPolicy(True, 0.0, 0, True)
    pol.on_state(RobotState(False, stopped=True))
    assert _actions(pol.due(0.0, True)) == [Action.RESET]
    pol.on_state(RobotState(False))
    assert _actions(pol.due(0.1, True)) == [Action.ENABLE]
    pol.on_state(RobotState(True))
    assert _actions(pol.due(0.2, True)) == [] and pol.enabled_by_us
    assert Action.DISABLE in _actions(pol.on_exit())


def test_no_reset_while_the_estop_is_pressed_and_the_requests_end_after_the_timeout() -> None:
    """E-stop pressed: no RESET nor ENABLE, one error line; after ENABLE_TIMEOUT_S no more requests."""
    pol = RobotPolicy(True, 0.0, 0, True)
    pol.on_state(RobotState(False, True, estop_button=1, estop_source=1))
    first = pol.due(0.0, True)
    assert _actions(first) == [] and any(r.error and "e-stop" in r.text for r in first)
    assert pol.due(ENABLE_TIMEOUT_S * 0.99, True) == []
    last = pol.due(ENABLE_TIMEOUT_S * 1.01, True)
    assert any("not enabled after" in r.text for r in last)
    assert _actions(pol.due(ENABLE_TIMEOUT_S * 2, True)) == []


def test_nothing_is_sent_to_a_robot_that_does_not_listen() -> None:
    """Not listening: no request, and the enable timeout has not started."""
    pol = RobotPolicy(True, 0.15, 1000, True)
    assert pol.due(100.0, False) == []
    assert Action.ENABLE in _actions(pol.due(100.0, True))


def test_settings_are_resent_every_second_and_set_back_on_exit() -> None:
    """Timeout and state rate: sent at once, again after 1 s, not sooner; on exit 0.2 s and 100 Hz; no DISABLE."""
    pol = RobotPolicy(False, 0.15, 1000, True)
    pol.on_state(RobotState(True))
    assert _actions(pol.due(0.0, True)) == [Action.COMMAND_TIMEOUT, Action.STATE_RATE]
    assert _actions(pol.due(0.99, True)) == []
    assert _actions(pol.due(1.0, True)) == [Action.COMMAND_TIMEOUT, Action.STATE_RATE]
    out = {r.action: r.value for r in pol.on_exit()}
    assert out == {Action.COMMAND_TIMEOUT: DEFAULT_COMMAND_TIMEOUT_S, Action.STATE_RATE: DEFAULT_STATE_RATE_HZ}
    assert RobotPolicy(False, 0.15, 1000, False).on_exit() == []


def test_a_robot_enabled_before_is_not_disabled_on_exit() -> None:
    """Already enabled at the first state: enable_on_start sends nothing more and the exit does not disable."""
    pol = RobotPolicy(True, 0.0, 0, True)
    pol.on_state(RobotState(True))
    pol.due(0.0, True)
    assert not pol.enabled_by_us and Action.DISABLE not in _actions(pol.on_exit())


def test_the_state_rate_is_raised_only_above_100_hz() -> None:
    """1 kHz: 1000; 100 Hz and below: 0 (left as the robot has it)."""
    assert default_state_rate(1000.0) == 1000 and default_state_rate(100.0) == 0 and default_state_rate(50.0) == 0


def test_an_enable_sent_before_any_state_counts_as_ours() -> None:
    """Enable requested before the first /robot/state, which then says enabled: disabled again on exit."""
    pol = RobotPolicy(True, 0.0, 0, True)
    assert _actions(pol.due(0.0, True)) == [Action.ENABLE]
    pol.on_state(RobotState(True))
    assert pol.enabled_by_us and Action.DISABLE in _actions(pol.on_exit())
