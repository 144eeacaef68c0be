"""Tests of baxter_sim.simulator.ArmSimulator on the real MuJoCo backend: the robot's behaviours around the physics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_dac.scenario import Scenario
from baxter_model.errors import ConfigError, ShapeError
from baxter_model.joints import JOINT_NAMES, TORQUE_LIMITS
from baxter_sim.build import build_simulator
from baxter_sim.command import POSITION_MODE, TORQUE_MODE
from baxter_sim.simulator import (
    IMPLAUSIBLE_TORQUE_FACTOR,
    MOTOR_LIMITS,
    POSITION,
    SUPPRESS_WINDOW_S,
    TORQUE,
    ArmSimulator,
    SimSettings,
)

NAMES = list(JOINT_NAMES)
Q0 = np.zeros(7)  # arm stretched out horizontally: S1's gravity torque is largest (~56 N·m)


def _sim(**settings: object) -> ArmSimulator:
    sim = build_simulator(Scenario.load(None, {"friction.c1": [0.0] * 7}))
    if settings:
        sim.settings = dataclasses.replace(sim.settings, **settings)
    sim.reset(Q0)
    return sim


def test_default_motor_limits_are_the_urdf_limits_with_s1_at_100() -> None:
    """Default motor limits: the URDF's 50/15 N·m except S1 at 100 N·m (Rethink's spring-less simulator)."""
    expected = TORQUE_LIMITS.copy()
    expected[1] = 100.0
    np.testing.assert_array_equal(MOTOR_LIMITS, expected)
    np.testing.assert_array_equal(Scenario.load().sim_settings().motor_limits, expected)


def test_total_motor_torque_is_clamped_to_the_motor_limit() -> None:
    """Command at the limit plus gravity compensation beyond it: the motor produces exactly its limit."""
    sim = _sim(motor_limits=TORQUE_LIMITS.copy())
    g = sim.gravity(Q0)
    assert abs(g[1]) > 50.0  # the case of the issue: S1's gravity alone exceeds its limit
    tau = np.zeros(7)
    tau[1] = 50.0 * np.sign(g[1])
    sim.command_torque(tau)
    sim.physics_step()
    assert sim.tau_applied[1] == pytest.approx(50.0 * np.sign(g[1]), abs=1e-12)
    assert np.all(np.abs(sim.tau_applied) <= TORQUE_LIMITS + 1e-12)
    assert sim.saturated_steps == 1
    np.testing.assert_allclose(sim.tau_applied[2:], g[2:], atol=1e-12)  # other joints: command 0 + g, unclamped


def test_total_below_the_motor_limit_is_command_plus_gravity() -> None:
    """With the default S1 limit (100 N·m) 40 N·m + 56 N·m of gravity is applied in full, nothing clamped."""
    sim = _sim()
    g = sim.gravity(Q0)
    tau = np.zeros(7)
    tau[1] = 40.0 * np.sign(g[1])
    sim.command_torque(tau)
    sim.physics_step()
    np.testing.assert_allclose(sim.tau_applied, tau + g, atol=1e-12)
    assert sim.saturated_steps == 0


def test_position_servo_total_is_clamped_and_cannot_hold_beyond_the_limit() -> None:
    """The position servo's total (PD + g) is clamped too: with S1 limited to 50 N·m the arm sags at q = 0."""
    strict = _sim(motor_limits=TORQUE_LIMITS.copy())
    default = _sim()
    for sim in (strict, default):
        sim.advance(0.5)
    assert np.max(np.abs(strict.tau_applied) - TORQUE_LIMITS) <= 1e-12
    assert strict.saturated_steps > 0
    sag_strict = abs(strict.true_state()[0][1])
    sag_default = abs(default.true_state()[0][1])
    assert sag_strict > 0.05  # [rad] S1 falls: 50 N·m cannot carry 56 N·m of gravity
    assert sag_default < 0.2 * sag_strict


def test_command_timeout_holds_the_position() -> None:
    """No command for command_timeout_s in torque mode: position mode at the position then, logged once."""
    sim = _sim()
    sim.set_command_timeout(0.05)
    tau = np.zeros(7)
    tau[6] = 0.5  # W2 spins while commanded
    assert sim.apply_command(TORQUE_MODE, NAMES, list(tau)) is None
    assert sim.mode == TORQUE
    sim.advance(0.05)
    assert sim.mode == TORQUE and sim.timeouts == 0
    sim.advance(0.01)
    assert sim.mode == POSITION and sim.timeouts == 1
    assert sim.q_des[6] > 0.001  # holds where it was at the timeout, not where it started
    assert len(sim.events) == 1 and "leaving torque mode" in sim.events[0]
    q1 = sim.true_state()[0].copy()
    sim.advance(0.5)
    assert np.max(np.abs(sim.true_state()[0] - q1)) < 0.01
    assert sim.timeouts == 1


def test_command_timeout_outside_its_range_is_refused() -> None:
    """A timeout of 1e300 s, 0, NaN or 61 s is refused (the timeout cannot be switched off); 60 s is taken."""
    from baxter_model.errors import ConfigError

    sim = _sim()
    for bad in (1e300, 0.0, float("nan"), 61.0, 1e-4):
        with pytest.raises(ConfigError, match="command timeout"):
            sim.set_command_timeout(bad)
    assert sim.command_timeout_s == 0.2
    sim.set_command_timeout(60.0)
    assert sim.command_timeout_s == 60.0


def test_suppression_window_lasts_0_2_s() -> None:
    """A suppression request switches gravity compensation off for SUPPRESS_WINDOW_S, then it returns."""
    sim = _sim()
    sim.physics_step()
    assert sim.gravity_compensation
    sim.suppress_gravity_compensation()
    sim.physics_step()
    assert not sim.gravity_compensation
    sim.advance(SUPPRESS_WINDOW_S - 0.01)
    assert not sim.gravity_compensation
    sim.advance(0.02)
    assert sim.gravity_compensation


def test_suppressed_compensation_is_not_added_in_torque_mode() -> None:
    """While suppressed the motor produces the command alone (no g added)."""
    sim = _sim()
    tau = np.full(7, 0.1)
    sim.command_torque(tau)
    sim.suppress_gravity_compensation()
    sim.physics_step()
    np.testing.assert_allclose(sim.tau_applied, tau, atol=1e-12)


def test_disabled_robot_ignores_commands_until_enabled() -> None:
    """A disabled robot rejects every command with the reason and keeps holding; enabled, it accepts them."""
    sim = _sim()
    sim.set_enabled(False)
    reason = sim.apply_command(TORQUE_MODE, NAMES, [1.0] * 7)
    assert reason is not None and reason.startswith("disabled:")
    assert sim.mode == POSITION
    assert sim.apply_command(POSITION_MODE, NAMES, [0.1] * 7) is not None
    np.testing.assert_array_equal(sim.q_des, Q0)
    sim.set_enabled(True)
    assert sim.apply_command(TORQUE_MODE, NAMES, [1.0] * 7) is None
    assert sim.mode == TORQUE


def test_disabling_leaves_torque_mode_and_holds() -> None:
    """Disabling while in torque mode holds the current position."""
    sim = _sim()
    sim.command_torque(np.full(7, 0.2))
    sim.advance(0.05)
    q = sim.true_state()[0].copy()
    sim.set_enabled(False)
    assert sim.mode == POSITION
    np.testing.assert_allclose(sim.q_des, q)


def test_implausible_torque_rejected_large_torque_clamped() -> None:
    """Beyond 10× the limit a torque is a corrupt message (rejected); between the limit and that, it is clamped."""
    sim = _sim()
    lim = sim.settings.torque_limits
    big = 2.0 * lim
    assert sim.apply_command(TORQUE_MODE, NAMES, list(big)) is None
    np.testing.assert_array_equal(sim.tau_cmd, lim)
    crazy = big.copy()
    crazy[3] = 1e308
    reason = sim.apply_command(TORQUE_MODE, NAMES, list(crazy))
    assert reason is not None and "implausible" in reason and "joint 4" in reason
    np.testing.assert_array_equal(sim.tau_cmd, lim)  # the previous command is kept
    at_bound = lim * IMPLAUSIBLE_TORQUE_FACTOR
    assert sim.apply_command(TORQUE_MODE, NAMES, list(-at_bound)) is None
    np.testing.assert_array_equal(sim.tau_cmd, -lim)


def test_motor_limits_validated() -> None:
    """Motor limits must be 7 positive values."""
    with pytest.raises(ConfigError, match="motor_limits"):
        SimSettings(motor_limits=np.array([50.0, 0.0, 50, 50, 15, 15, 15]))
    with pytest.raises(ShapeError, match="motor_limits: expected 7 values"):
        SimSettings(motor_limits=np.array([50.0, 50.0]))


def test_start_outside_the_joint_limits_and_huge_friction_are_refused() -> None:
    """initial_positions beyond a joint limit and friction.c1 above 100 N·m are refused, naming the field."""
    sim = _sim()
    with pytest.raises(ConfigError, match=r"initial_positions: joint 1 at 10.000 rad is outside its limits"):
        sim.reset(np.full(7, 10.0))
    with pytest.raises(ConfigError, match="friction.c1"):
        Scenario.load(None, {"friction.c1": [1e9] * 7})


def test_far_position_command_moves_at_the_speed_ratio() -> None:
    """A POSITION_MODE target 0.6 rad away is reached at ≤ speed ratio × velocity limit, faster with a higher ratio."""
    target = Q0.copy()
    target[3] = 0.6  # E1
    peaks = {}
    for ratio in (0.3, 1.0):
        sim = _sim()
        sim.set_speed_ratio(ratio)
        assert sim.apply_command(POSITION_MODE, NAMES, list(target)) is None
        qd_peak = 0.0
        for _ in range(300):  # 3 s
            sim.advance(0.01)
            qd_peak = max(qd_peak, abs(sim.true_state()[1][3]))
        peaks[ratio] = qd_peak
        assert abs(sim.true_state()[0][3] - 0.6) < 0.02  # arrives and holds
        assert qd_peak <= 1.15 * ratio * 1.5  # E1's URDF limit 1.5 rad/s (servo lag allowed)
    assert peaks[1.0] > 2.0 * peaks[0.3]


def test_speed_ratio_is_checked() -> None:
    """A speed ratio outside [0, 1] or NaN is refused and the old one kept."""
    sim = _sim()
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ConfigError):
            sim.set_speed_ratio(bad)
    assert sim.speed_ratio == 0.3


def test_velocity_mode_tracks_the_command_within_the_limits_and_times_out() -> None:
    """VELOCITY_MODE: E1 reaches 0.3 rad/s; a 10 rad/s target is clamped to the limit; no command for the timeout: hold."""
    from baxter_model.joints import QD_LIMITS
    from baxter_sim.command import VELOCITY_MODE
    from baxter_sim.simulator import VELOCITY

    sim = _sim()
    sim.reset(np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]))
    cmd = np.zeros(7)
    cmd[3] = 0.3
    for _ in range(30):
        assert sim.apply_command(VELOCITY_MODE, NAMES, cmd) is None
        sim.advance(0.01)
    assert sim.mode == VELOCITY and abs(sim.true_state()[1][3] - 0.3) < 0.03
    assert sim.apply_command(VELOCITY_MODE, NAMES, [10.0] + [0.0] * 6) is None
    assert sim.qd_des[0] == QD_LIMITS[0]
    assert "implausible" in sim.apply_command(VELOCITY_MODE, NAMES, [10.0 * QD_LIMITS[0] * 1.01] + [0.0] * 6)
    sim.advance(sim.command_timeout_s + 0.01)
    assert sim.mode == POSITION and "leaving velocity mode" in sim.events[-1]


def test_raw_position_mode_sets_the_setpoint_at_once() -> None:
    """RAW_POSITION_MODE: the servo's setpoint is the target at once; POSITION_MODE moves it at the speed ratio."""
    from baxter_sim.command import RAW_POSITION_MODE

    target = np.full(7, 0.2)
    raw, smooth = _sim(), _sim()
    assert raw.apply_command(RAW_POSITION_MODE, NAMES, target) is None
    assert smooth.apply_command(POSITION_MODE, NAMES, target) is None
    raw.physics_step()
    smooth.physics_step()
    np.testing.assert_allclose(raw.q_servo, target)
    assert np.all(np.abs(smooth.q_servo) < 0.01)


def test_bridge_safe_cmd_executes_torques_as_velocities() -> None:
    """bridge_safe_cmd: 0.3 'N·m' on E1 drives it at 0.3 rad/s, as baxter_bridge's SAFE_CMD build forwards it."""
    from baxter_sim.simulator import VELOCITY

    sim = _sim(bridge_safe_cmd=True)
    sim.reset(np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]))
    cmd = np.zeros(7)
    cmd[3] = 0.3
    for _ in range(30):
        assert sim.apply_command(TORQUE_MODE, NAMES, cmd) is None
        sim.advance(0.01)
    assert sim.mode == VELOCITY and abs(sim.true_state()[1][3] - 0.3) < 0.03


def test_stop_estop_reset_and_enable_follow_the_robot() -> None:
    """Stop: disabled, enable refused until reset; e-stop: reset refused while pressed, allowed once released."""
    from baxter_sim.simulator import ESTOP_BUTTON_PRESSED, ESTOP_BUTTON_RELEASED, ESTOP_BUTTON_UNPRESSED

    sim = _sim()
    sim.stop()
    assert not sim.enabled and sim.stopped
    assert "reset it first" in sim.set_enabled(True) and not sim.enabled
    assert sim.super_reset() is None and not sim.stopped and not sim.enabled
    assert sim.set_enabled(True) is None and sim.enabled
    sim.press_estop()
    assert not sim.enabled and sim.stopped and sim.estop_button == ESTOP_BUTTON_PRESSED
    assert "e-stop is pressed" in sim.super_reset() and sim.stopped
    assert "stopped" in sim.apply_command(TORQUE_MODE, NAMES, [0.0] * 7)
    sim.release_estop()
    assert sim.estop_button == ESTOP_BUTTON_RELEASED and sim.stopped
    assert sim.super_reset() is None and sim.estop_button == ESTOP_BUTTON_UNPRESSED
    assert sim.set_enabled(True) is None and sim.enabled
    sim.set_error(True)
    assert not sim.enabled and "in error" in sim.set_enabled(True)
    assert sim.super_reset() is None and sim.set_enabled(True) is None


def test_a_hand_on_the_cuff_is_zero_g_unless_suppressed() -> None:
    """Cuff grasped: a torque command has no effect (zero-g); with suppress_cuff_interaction within 0.2 s it acts."""
    from baxter_sim.simulator import CUFF_SUPPRESS_WINDOW_S

    tau = np.zeros(7)
    tau[6] = 0.3
    moved = {}
    for suppress in (False, True):
        sim = _sim()
        sim.cuff_grasped = True
        q0 = sim.true_state()[0].copy()
        for _ in range(20):
            if suppress:
                sim.suppress_cuff_interaction()
            sim.command_torque(tau)
            sim.advance(CUFF_SUPPRESS_WINDOW_S / 4)
        moved[suppress] = abs(sim.true_state()[0][6] - q0[6])
    assert moved[True] > 0.5 and moved[False] < 0.05, moved
