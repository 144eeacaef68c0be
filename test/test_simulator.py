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


# ----- the robot's rules at their edges, with their whole texts (issue 21, mutation survivors) -----
def _raises(exc: type, fn, *args, **kw) -> str:  # noqa: ANN001
    with pytest.raises(exc) as err:
        fn(*args, **kw)
    return str(err.value)


def test_sim_settings_refuse_bad_values_by_name_and_take_the_edges() -> None:
    """SimSettings: 6 values named per field; motor limits > 0 (0.5 taken), friction ≥ 0 (0 taken), finite noise ≥ 0."""
    assert _raises(ShapeError, SimSettings, friction_c1=[0.0] * 6).startswith("friction.c1: expected 7 values")
    assert _raises(ShapeError, SimSettings, torque_limits=[1.0] * 6).startswith("torque_limits: expected 7 values")
    assert _raises(ConfigError, SimSettings, motor_limits=[0.0] + [1.0] * 6) == "motor_limits: expected values > 0 N·m"
    assert _raises(ConfigError, SimSettings, friction_c1=[-0.1] + [0.0] * 6) == "friction.c1: expected values >= 0"
    assert _raises(ConfigError, SimSettings, noise_q_std=float("nan")) == \
        "noise_q_std: expected a finite value >= 0, got nan"
    assert _raises(ConfigError, SimSettings, noise_qd_std=-1.0) == "noise_qd_std: expected a finite value >= 0, got -1.0"
    ok = SimSettings(motor_limits=[0.5] * 7, friction_c1=[0.0] * 7, noise_q_std=0.0, friction_c2=0.0)
    assert ok.motor_limits.tolist() == [0.5] * 7


def test_a_simulator_keeps_its_settings_and_starts_enabled_unstopped_with_the_e_stop_released() -> None:
    """A simulator built with settings keeps them; it starts enabled, not stopped or in error, e-stop unpressed."""
    from baxter_sim.simulator import ESTOP_BUTTON_UNPRESSED, ESTOP_SOURCE_NONE

    sim = build_simulator(Scenario.load(None, {"friction.c1": [0.25] * 7}))
    assert sim.settings.friction_c1.tolist() == [0.25] * 7
    assert sim.enabled is True and sim.stopped is False and sim.error is False and sim.cuff_grasped is False
    assert sim.estop_button == ESTOP_BUTTON_UNPRESSED and sim.estop_source == ESTOP_SOURCE_NONE
    assert sim.mode == POSITION and sim.timeouts == 0 and sim.last_command_t == 0.0
    np.testing.assert_array_equal(sim.tau_cmd, np.zeros(7))


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_reset_takes_a_start_at_a_joint_limit_and_refuses_one_beyond_it(side: str) -> None:
    """reset: E1 at its limit ± 1e-9 is taken, 1e-6 beyond refused naming joint, value and limits; q̇0 is applied."""
    from baxter_model.joints import Q_LOWER, Q_UPPER

    sim = _sim()
    lim = Q_LOWER[3] if side == "lower" else Q_UPPER[3]
    sign = -1.0 if side == "lower" else 1.0
    q = np.zeros(7)
    for v in (lim, lim + sign * 1e-9):
        q[3] = v
        sim.reset(q)
    q[3] = lim + sign * 1e-6
    assert _raises(ConfigError, sim.reset, q) == (f"initial_positions: joint 4 at {q[3]:.3f} rad is outside its "
                                                  f"limits [{Q_LOWER[3]:.3f}, {Q_UPPER[3]:.3f}] rad")
    qd0 = np.linspace(-0.1, 0.1, 7)
    sim.reset(Q0, qd0)
    np.testing.assert_allclose(sim.true_state()[1], qd0)
    assert _raises(ShapeError, sim.reset, Q0, [0.0] * 6).startswith("qd0: ")
    assert _raises(ShapeError, sim.reset, [0.0] * 6).startswith("q0: ")


def test_a_robot_that_is_not_enabled_says_why_it_ignores_a_command() -> None:
    """Disabled, stopped or in error: the command is refused with that word first and how to enable."""
    tail = ": the robot ignores commands until enabled (on /robot/set_super_enable)"
    sim = _sim()
    sim.set_enabled(False)
    assert sim.apply_command(TORQUE_MODE, NAMES, [0.0] * 7) == "disabled" + tail
    sim = _sim()
    sim.set_error(True)
    assert sim.apply_command(TORQUE_MODE, NAMES, [0.0] * 7) == "in error" + tail
    assert sim.set_enabled(True) == "enable refused: the robot is in error (reset it first: /robot/set_super_reset)"
    sim = _sim()
    sim.stop()
    assert sim.apply_command(TORQUE_MODE, NAMES, [0.0] * 7) == "stopped" + tail
    assert sim.set_enabled(True) == "enable refused: the robot is stopped (reset it first: /robot/set_super_reset)"
    from baxter_sim.simulator import ESTOP_SOURCE_UNKNOWN

    assert sim.estop_source == ESTOP_SOURCE_UNKNOWN
    sim.press_estop()
    assert sim.super_reset() == "reset refused: the e-stop is pressed (release it, then reset)"


def test_implausible_commands_are_refused_naming_the_value_joint_and_limit() -> None:
    """A torque beyond 10× its limit and a velocity beyond 10× its limit are refused with the numbers."""
    from baxter_sim.command import VELOCITY_MODE

    sim = _sim()
    tau = [0.0] * 7
    tau[1] = 600.0
    assert sim.apply_command(TORQUE_MODE, NAMES, tau) == \
        "command: torque 600 N·m for joint 2 is implausible (more than 10× its limit 50)"
    qd = [0.0] * 7
    qd[0] = -20.0
    assert sim.apply_command(VELOCITY_MODE, NAMES, qd) == \
        "command: velocity -20 rad/s for joint 1 is implausible (more than 10× its limit 1.5)"


def test_enabling_an_enabled_robot_keeps_its_torque_mode() -> None:
    """set_enabled(True) on an enabled robot in torque mode changes nothing; disabling it holds position."""
    sim = _sim()
    sim.command_torque(np.zeros(7))
    assert sim.set_enabled(True) is None and sim.mode == TORQUE
    sim.set_enabled(False)
    assert sim.mode == POSITION


def test_the_command_timeout_and_the_speed_ratio_take_their_lower_edges() -> None:
    """The command timeout takes its lowest value (1 ms) and the speed ratio 0; beyond, refused with the value."""
    from baxter_sim.params import COMMAND_TIMEOUT_RANGE_S

    sim = _sim()
    sim.set_command_timeout(COMMAND_TIMEOUT_RANGE_S[0])
    assert sim.command_timeout_s == COMMAND_TIMEOUT_RANGE_S[0]
    sim.set_speed_ratio(0.0)
    assert sim.speed_ratio == 0.0
    assert _raises(ConfigError, sim.set_speed_ratio, 1.5) == "speed ratio: expected a value in [0, 1], got 1.5"


def test_velocity_commands_are_clamped_both_ways_and_a_converted_torque_becomes_one() -> None:
    """Velocity targets are clamped to ±the limits; with bridge_safe_cmd a torque command is that velocity target."""
    from baxter_model.joints import QD_LIMITS

    sim = _sim()
    sim.command_velocity(np.full(7, -10.0))
    np.testing.assert_array_equal(sim.qd_des, -QD_LIMITS)
    sim = _sim(bridge_safe_cmd=True)
    out = sim.command_torque(np.full(7, 0.5))
    assert sim.mode == "velocity"
    np.testing.assert_array_equal(out, np.full(7, 0.5))


def test_position_commands_move_the_setpoint_at_the_speed_ratio_both_ways_from_where_the_arm_is() -> None:
    """The position setpoint moves ratio × dt × q̇_max a step both ways, from the arm after torque mode; raw jumps."""
    from baxter_model.joints import QD_LIMITS

    sim = _sim()
    sim.set_speed_ratio(0.5)
    reach = 0.5 * sim.backend.dt * QD_LIMITS
    for sign in (1.0, -1.0):
        start = sim.q_servo.copy()
        sim.command_position(start + sign * 0.3)
        sim.physics_step()
        np.testing.assert_allclose(sim.q_servo - start, sign * reach, rtol=1e-12)
    before = sim.q_servo.copy()
    sim.command_position(before + 0.1)  # a new target in position mode: the setpoint is kept
    np.testing.assert_array_equal(sim.q_servo, before)
    sim.command_torque(np.zeros(7))
    sim.advance(0.05)
    sim.command_position(Q0)
    np.testing.assert_array_equal(sim.q_servo, sim.true_state()[0])
    sim.command_position(Q0 + 0.05, raw=True)
    np.testing.assert_array_equal(sim.q_servo, Q0 + 0.05)


def test_the_command_timeout_holds_after_it_and_counts_each_time() -> None:
    """Torque mode lasts up to the timeout without a command; two steps past it the arm holds, said in full, counted."""
    sim = _sim()
    sim.set_command_timeout(0.25)
    dt = sim.backend.dt
    for k in (1, 2):
        sim.command_torque(np.zeros(7))
        start = sim.time
        while sim.time - start < 0.25 - dt / 2:
            sim.physics_step()
        assert sim.mode == TORQUE, sim.time - start
        sim.advance(2 * dt)
        assert sim.mode == POSITION and sim.timeouts == k
    assert sim.events[-1] == "no joint command for 0.25 s: leaving torque mode, holding position"


def test_friction_opposes_the_motion() -> None:
    """Eq. 2 with c1 = 5 N·m: a joint moving at 0.5 rad/s in zero-torque mode slows faster than without friction."""
    speeds = []
    for c1 in (0.0, 5.0):
        sim = _sim(friction_c1=np.full(7, c1))
        qd0 = np.zeros(7)
        qd0[0] = 0.5
        sim.reset(Q0, qd0)
        sim.command_torque(np.zeros(7))
        sim.advance(0.05)
        speeds.append(sim.true_state()[1][0])
    assert 0.0 <= speeds[1] < speeds[0] - 0.05, speeds


def test_position_mode_keeps_gravity_compensation_while_torque_mode_suppression_removes_it() -> None:
    """Suppression requests remove g(q) from torque commands only: a position hold does not sag; torque mode does."""
    sag = {}
    for mode in ("position", "torque"):
        sim = _sim()
        if mode == "torque":
            sim.command_torque(np.zeros(7))
        for _ in range(int(0.3 / sim.backend.dt)):
            sim.suppress_gravity_compensation()
            if mode == "torque" and sim.time - sim.last_command_t > 0.1:
                sim.command_torque(np.zeros(7))
            sim.physics_step()
        assert sim.gravity_compensation is False
        sag[mode] = abs(sim.true_state()[0][1] - Q0[1])
    assert sag["position"] < 0.02 < sag["torque"], sag


def test_the_motor_limit_clamps_the_total_torque_both_ways_and_counts_the_steps() -> None:
    """S1 at −50 N·m plus its −56 N·m of gravity compensation is clamped at the 100 N·m motor limit; ±5 at 5 N·m."""
    sim = _sim()
    tau = np.zeros(7)
    tau[1] = -50.0
    sim.command_torque(tau)
    sim.physics_step()
    sim.physics_step()
    assert sim.tau_applied[1] == -MOTOR_LIMITS[1] and sim.saturated_steps == 2
    for sign in (1.0, -1.0):
        low = _sim(motor_limits=np.full(7, 5.0))
        low.command_torque(sign * np.full(7, 5.0))
        low.physics_step()
        assert (np.abs(low.tau_applied) <= 5.0).all() and (sign * low.tau_applied).max() == 5.0


def test_measurement_noise_has_its_std_from_the_seed_and_none_when_off() -> None:
    """noise_q_std 0.01 and noise_qd_std 0.05: 4000 samples have those stds (±10 %), the same after a reset; 0: exact."""
    sim = _sim(noise_q_std=0.01, noise_qd_std=0.05, seed=3)
    q_true, qd_true = sim.true_state()
    samples = [sim.measure() for _ in range(4000)]
    dq = np.array([s[0] for s in samples]) - q_true
    dqd = np.array([s[1] for s in samples]) - qd_true
    assert abs(dq.std() / 0.01 - 1) < 0.1 and abs(dqd.std() / 0.05 - 1) < 0.1
    assert abs(dq.mean()) < 0.001 and abs(dqd.mean()) < 0.005  # zero-mean
    assert not np.array_equal(dq[:, 0], dq[:, 1]) and not np.array_equal(dqd[:, 0], dqd[:, 1])  # per joint
    sim.reset(Q0)
    again = sim.measure()
    sim.reset(Q0)
    np.testing.assert_array_equal(sim.measure()[0], again[0])  # the seed restarts the noise
    quiet = _sim()
    np.testing.assert_array_equal(quiet.measure()[0], quiet.true_state()[0])
    np.testing.assert_array_equal(quiet.measure()[1], quiet.true_state()[1])


def test_a_scheduled_payload_change_happens_at_its_time() -> None:
    """schedule_payload_change(0.1 s, 2 kg): the model is the 2 kg one from the step at 0.1 s on, not before."""
    sim = _sim()
    sim.schedule_payload_change(0.1, 2.0)
    loaded = sim.backend._model_for(2.0)
    while sim.time < 0.1 - 1e-9:
        assert sim.backend.model is not loaded
        sim.physics_step()
    sim.physics_step()
    assert sim.backend.model is loaded
    sim.advance(0.01)  # and the steps after it run on
    assert sim.backend.model is loaded


def test_friction_grows_with_friction_c2_as_tanh_of_c2_times_the_speed() -> None:
    """At 0.5 rad/s, c2 = 4 s/rad gives tanh(2) = 0.96 of c1 and c2 = 1 gives tanh(0.5) = 0.46: the first slows more."""
    speeds = {}
    for c2 in (1.0, 4.0):
        sim = _sim(friction_c1=np.full(7, 5.0), friction_c2=c2)
        qd0 = np.zeros(7)
        qd0[0] = 0.5
        sim.reset(Q0, qd0)
        sim.command_torque(np.zeros(7))
        sim.advance(0.02)
        speeds[c2] = sim.true_state()[1][0]
    assert speeds[4.0] < speeds[1.0] - 0.01, speeds


def test_direct_commands_of_the_wrong_length_name_their_argument() -> None:
    """command_torque, command_velocity and command_position refuse 6 values naming tau, qd_des and q_des."""
    sim = _sim()
    assert _raises(ShapeError, sim.command_torque, [0.0] * 6).startswith("tau: ")
    assert _raises(ShapeError, sim.command_velocity, [0.0] * 6).startswith("qd_des: ")
    assert _raises(ShapeError, sim.command_position, [0.0] * 6).startswith("q_des: ")
