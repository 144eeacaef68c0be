"""The simulated robot: what Baxter's joint controller board does around the physics.

:class:`ArmSimulator` is engine-independent (it drives a
:class:`~baxter_sim.backend.PhysicsBackend`) and ROS-independent; the offline
simulation and the ROS ``sim`` node both use it. Per physics step it applies

    τ_motor = clamp(clamp(τ_cmd, ±τ_max) + g_robot(q)·[gravity compensation on], ±τ_motor_max)
    τ_joint = τ_motor + F(q̇)

with the friction of eq. 2, F = −c1·tanh(c2·q̇), and g_robot the gravity
torque of the robot's *own* nominal model (no payload), as the real robot's
built-in gravity compensation. The command is held between control periods
(zero-order hold). In position mode the robot's internal joint servo
τ_motor = clamp(Kp·(q_s − q) − Kd·q̇ + g_robot, ±τ_motor_max) replaces the torque command; its
setpoint q_s moves towards the commanded q_des at no more than speed ratio × the URDF velocity
limit (the robot's ``set_speed_ratio``, 0.3 by default as in baxter_interface), so a far
position command is a bounded-speed motion, not a step.

**The actuator limit acts on what the motor produces** (τ_motor, the command *plus* the
gravity compensation), not on the command alone: before, S1's motor torque reached 56 N·m
(71 N·m with a 2 kg payload) above its 50 N·m limit because g_robot was added after the clamp.
τ_max (``controller.torque_limits``) clamps the command, τ_motor_max (:data:`MOTOR_LIMITS`,
parameter ``motor_limits``) the total. S1's τ_motor_max is 100 N·m, not the URDF's 50: the
real S1 has gravity springs that carry part of the arm's weight (Rethink SDK wiki, "Gravity
Compensation": the springs attached to S1 need compensation torques from an internal spring
model), but Rethink publishes no values for them (not the wiki, baxter_interface,
baxter_simulator nor the URDF), so they are not modelled here; Rethink's own simulator, which
has no spring either, raised S1's effort limit from 50 to 100 N·m for that reason
(RethinkRobotics/baxter_common PR #45, 2014). With ``motor_limits`` S1 = 50 the sim's motor
carries the whole gravity torque alone and saturates on the paper's trajectory (docs/simulator.md).
:attr:`ArmSimulator.saturated_steps` counts physics steps in which the total was clamped.

The robot's behaviours around the physics live here too (the ROS ``sim`` node only
translates messages), all in simulated time:

* enable state: commands are ignored while disabled (the real robot starts disabled);
* command timeout: in torque mode, no valid command for ``command_timeout_s`` (0.2 s) →
  the robot leaves torque mode and holds its position;
* gravity-compensation suppression: a suppress request holds for 0.2 s
  (:data:`SUPPRESS_WINDOW_S`; the real robot wants them faster than 5 Hz);
* position-mode speed: :meth:`ArmSimulator.set_speed_ratio` (0–1, the topic
  ``/robot/limb/right/set_speed_ratio``) bounds the servo setpoint's speed;
* command plausibility (:meth:`ArmSimulator.apply_command`): unknown modes, names,
  lengths, non-finite values, positions outside the limits and torques beyond
  :data:`IMPLAUSIBLE_TORQUE_FACTOR` × the limit are rejected with the reason; torques
  between the limit and that bound are clamped, as the robot does.

Events (a timeout, a rejected command) are queued in :attr:`ArmSimulator.events` for the
shell to log.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np

from baxter_model.errors import ConfigError
from baxter_model.joints import N_JOINTS, Q_LOWER, Q_UPPER, QD_LIMITS, TORQUE_LIMITS, joint_vector, per_joint
from baxter_sim.backend import PhysicsBackend
from baxter_sim.command import (
    RAW_POSITION_MODE,
    TORQUE_MODE,
    VELOCITY_MODE,
    parse_command,
)
from baxter_sim.params import COMMAND_TIMEOUT_RANGE_S

TORQUE = "torque"
POSITION = "position"
VELOCITY = "velocity"
ZERO_G = "zero-g"  # a hand on the cuff, not suppressed: the arm floats under its own gravity compensation

#: Gains of the simulated robot's internal velocity loop (our choice; Rethink does not publish them): about
#: 50/s of bandwidth on every joint at the start posture (gain / diagonal inertia), a 20 ms time constant.
VELOCITY_KV = np.array([150.0, 150.0, 40.0, 40.0, 6.0, 6.0, 3.0])  # [N·m·s/rad]
#: A velocity command beyond this factor times the joint's limit is a corrupt message: rejected, not clamped.
IMPLAUSIBLE_VELOCITY_FACTOR = 10.0
CUFF_SUPPRESS_WINDOW_S = 0.2  # [s] a suppress_cuff_interaction request holds this long (as the gravity one)

# /robot/state's e-stop fields (baxter_core_msgs/AssemblyState constants).
ESTOP_BUTTON_UNPRESSED, ESTOP_BUTTON_PRESSED, ESTOP_BUTTON_RELEASED = 0, 1, 3
ESTOP_SOURCE_NONE, ESTOP_SOURCE_USER, ESTOP_SOURCE_UNKNOWN = 0, 1, 2

SUPPRESS_WINDOW_S = 0.2  # [s] suppression holds while requests arrive faster than 5 Hz
#: A torque command beyond this factor times the joint's limit is a corrupt message: rejected, not clamped.
IMPLAUSIBLE_TORQUE_FACTOR = 10.0

#: [N·m] (7,) default clamp of the motor's total torque: the URDF's limits, S1 100 N·m (module docstring).
MOTOR_LIMITS = np.array([50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0])

#: Gains of the simulated robot's internal position servo (our choice; Rethink does not publish them).
POSITION_KP = np.array([400.0, 400.0, 200.0, 200.0, 40.0, 40.0, 20.0])  # [N·m/rad]
POSITION_KD = np.array([20.0, 20.0, 10.0, 10.0, 2.0, 2.0, 1.0])  # [N·m·s/rad]
DEFAULT_SPEED_RATIO = 0.3  # position-mode speed ratio at start (baxter_interface's default joint position speed)


def _implausible(values: np.ndarray, limits: np.ndarray, factor: float, what: str, unit: str) -> str:
    """The reason a command is a corrupt message (a value beyond ``factor`` × its limit), or ''."""
    over = np.flatnonzero(np.abs(values) > factor * limits)
    if not over.size:
        return ""
    j = int(over[0])
    return (f"command: {what} {values[j]:.4g} {unit} for joint {j + 1} is implausible "
            f"(more than {factor:g}× its limit {limits[j]:g})")


@dataclasses.dataclass
class SimSettings:
    """Robot-side settings of the simulation.

    Attributes:
        friction_c1: [N·m] (7,) Coulomb friction magnitudes of eq. 2.
        friction_c2: [s/rad] smoothing of eq. 2.
        gravity_compensation: the robot adds its own g(q) to torque commands.
        torque_limits: [N·m] (7,) clamp of torque commands.
        motor_limits: [N·m] (7,) clamp of the motor's total torque (command + gravity compensation).
        noise_q_std: [rad] std of the noise on measured q.
        noise_qd_std: [rad/s] std of the noise on measured q̇.
        seed: seed of the measurement noise.
        bridge_safe_cmd: TORQUE_MODE and RAW_POSITION_MODE commands are executed as VELOCITY_MODE with the
            same values, as baxter_bridge's default build (CMake option SAFE_CMD: ``mode = min(mode, 2)``,
            baxter_common_ros2 ``baxter_bridge/src/factory_2to1.cpp``) forwards them to the robot.

    """

    friction_c1: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    friction_c2: float = 50.0
    gravity_compensation: bool = True
    torque_limits: np.ndarray = dataclasses.field(default_factory=lambda: TORQUE_LIMITS.copy())
    motor_limits: np.ndarray = dataclasses.field(default_factory=lambda: MOTOR_LIMITS.copy())
    noise_q_std: float = 0.0
    noise_qd_std: float = 0.0
    seed: int = 0
    bridge_safe_cmd: bool = False

    def __post_init__(self) -> None:
        """Validate shapes and signs."""
        self.friction_c1 = per_joint(self.friction_c1, "friction.c1")
        self.torque_limits = per_joint(self.torque_limits, "torque_limits")
        self.motor_limits = per_joint(self.motor_limits, "motor_limits")
        if np.any(self.motor_limits <= 0):
            raise ConfigError("motor_limits: expected values > 0 N·m")
        if np.any(self.friction_c1 < 0):
            raise ConfigError("friction.c1: expected values >= 0")
        for name in ("friction_c2", "noise_q_std", "noise_qd_std"):
            v = float(getattr(self, name))
            if not np.isfinite(v) or v < 0:
                raise ConfigError(f"{name}: expected a finite value >= 0, got {v}")
            setattr(self, name, v)


class ArmSimulator:
    """Baxter's right arm as the controller sees it: commands in, measurements out.

    Args:
        backend: the physics engine.
        gravity: g_robot(q) -> [N·m] (7,), the robot's nominal gravity model.
        settings: friction, gravity compensation, clamp, noise.

    """

    def __init__(
        self,
        backend: PhysicsBackend,
        gravity: Callable[[np.ndarray], np.ndarray],
        settings: SimSettings | None = None,
    ) -> None:
        """Wrap ``backend``; the state starts at q = 0 at rest."""
        self.backend = backend
        self.gravity = gravity
        self._views = getattr(backend, "state_views", backend.state)
        self._friction_for: SimSettings | None = None
        self._neg_c1 = np.zeros(N_JOINTS)
        self.settings = settings or SimSettings()
        self.enabled = True
        # The robot's state as /robot/state reports it (baxter_interface robot_enable.py; baxter_simulator
        # baxter_emulator.cpp): stopped by set_super_stop or the e-stop, cleared by set_super_reset.
        self.stopped = False
        self.error = False
        self.estop_button = ESTOP_BUTTON_UNPRESSED
        self.estop_source = ESTOP_SOURCE_NONE
        self.cuff_grasped = False  # a hand on the cuff (a test sets it)
        self.last_cuff_suppress_t = -np.inf  # [s] sim time of the last suppress_cuff_interaction
        self.command_timeout_s = 0.2  # [s] torque mode is left after this long without a command
        self.set_speed_ratio(DEFAULT_SPEED_RATIO)  # position mode: setpoint speed ≤ this × QD_LIMITS
        self.events: list[str] = []
        self.reset(np.zeros(N_JOINTS))

    def reset(self, q0: np.ndarray, qd0: np.ndarray | None = None) -> None:
        """Restart at ``q0`` [rad] (velocity ``qd0`` or 0), holding that position, time 0.

        Raises:
            ConfigError: ``q0`` outside the joint limits (the physics then diverged at once: 9229 rad).

        """
        q0 = joint_vector(q0, "q0")
        out = np.flatnonzero((q0 < Q_LOWER - 1e-9) | (q0 > Q_UPPER + 1e-9))
        if out.size:
            j = int(out[0])
            raise ConfigError(f"initial_positions: joint {j + 1} at {q0[j]:.3f} rad is outside its limits "
                              f"[{Q_LOWER[j]:.3f}, {Q_UPPER[j]:.3f}] rad")
        qd0 = np.zeros(N_JOINTS) if qd0 is None else joint_vector(qd0, "qd0")
        self.backend.reset(q0, qd0)
        self.rng = np.random.default_rng(self.settings.seed)
        self.mode = POSITION
        self.q_des = q0.copy()  # [rad] position-mode target
        self.qd_des = np.zeros(N_JOINTS)  # [rad/s] velocity-mode target (within the velocity limits)
        self.q_servo = q0.copy()  # [rad] the servo's setpoint, moving to q_des at the speed ratio's bound
        self.tau_cmd = np.zeros(N_JOINTS)  # [N·m] clamped torque command (held)
        self.gravity_compensation = self.settings.gravity_compensation
        self.tau_applied = np.zeros(N_JOINTS)  # [N·m] last motor torque τ_motor (clamped, without friction)
        self.saturated_steps = 0  # physics steps in which the total motor torque was clamped
        self._payload_change: tuple[float, float] | None = None
        self.last_command_t = 0.0  # [s] sim time of the last valid command
        self.last_suppress_t = -np.inf  # [s] sim time of the last suppression request
        self.timeouts = 0

    # ----- the robot's interface -----
    def apply_command(self, mode: int, names: Sequence[str], values: Sequence[float]) -> str | None:
        """Check and apply a JointCommand's fields; return None, or the reason it was rejected.

        The four modes are executed as the robot does: POSITION_MODE moves the servo's setpoint at the
        speed ratio's bound, RAW_POSITION_MODE sets it at once, VELOCITY_MODE runs the robot's velocity
        loop (targets clamped to the velocity limits), TORQUE_MODE adds the robot's gravity compensation.
        With ``bridge_safe_cmd`` TORQUE and RAW_POSITION arrive as VELOCITY with the same numbers.
        """
        parsed = parse_command(mode, names, values)
        if isinstance(parsed, str):
            return parsed
        if not self.enabled:
            why = "stopped" if self.stopped else "in error" if self.error else "disabled"
            return f"{why}: the robot ignores commands until enabled (on /robot/set_super_enable)"
        mode = parsed.mode
        if self.settings.bridge_safe_cmd:
            mode = min(mode, VELOCITY_MODE)
        if mode == TORQUE_MODE:
            why = _implausible(parsed.values, self.settings.torque_limits, IMPLAUSIBLE_TORQUE_FACTOR, "torque", "N·m")
            if why:
                return why
            self.command_torque(parsed.values)
        elif mode == VELOCITY_MODE:
            why = _implausible(parsed.values, QD_LIMITS, IMPLAUSIBLE_VELOCITY_FACTOR, "velocity", "rad/s")
            if why:
                return why
            self.command_velocity(parsed.values)
        else:
            self.command_position(parsed.values, raw=mode == RAW_POSITION_MODE)
        return None

    # ----- the robot's state (/robot/state) -----
    def stop(self) -> None:
        """``/robot/set_super_stop``: disabled and stopped until a reset (the emulator's estop_source UNKNOWN)."""
        self.set_enabled(False)
        self.stopped = True
        self.estop_source = ESTOP_SOURCE_UNKNOWN

    def press_estop(self) -> None:
        """The e-stop button pressed: disabled and stopped; a reset is refused while it stays pressed."""
        self.set_enabled(False)
        self.stopped = True
        self.estop_button, self.estop_source = ESTOP_BUTTON_PRESSED, ESTOP_SOURCE_USER

    def release_estop(self) -> None:
        """The e-stop button released: still stopped until a reset (as the real robot)."""
        if self.estop_button == ESTOP_BUTTON_PRESSED:
            self.estop_button = ESTOP_BUTTON_RELEASED

    def set_error(self, error: bool) -> None:
        """A fault of the robot (a test sets it): disabled and in error until a reset (False: the cause is gone)."""
        if error:
            self.set_enabled(False)
            self.error = True

    def super_reset(self) -> str | None:
        """``/robot/set_super_reset``: clear stop and error (left disabled); the reason when refused."""
        if self.estop_button == ESTOP_BUTTON_PRESSED:
            return "reset refused: the e-stop is pressed (release it, then reset)"
        self.stopped = self.error = False
        self.estop_button, self.estop_source = ESTOP_BUTTON_UNPRESSED, ESTOP_SOURCE_NONE
        return None

    def suppress_cuff_interaction(self) -> None:
        """A ``suppress_cuff_interaction`` request: a hand on the cuff leaves the commands in force 0.2 s."""
        self.last_cuff_suppress_t = self.time

    def suppress_gravity_compensation(self) -> None:
        """A suppression request: no gravity compensation for the next :data:`SUPPRESS_WINDOW_S`."""
        self.last_suppress_t = self.time

    def set_enabled(self, enabled: bool) -> str | None:
        """Enable or disable the robot; disabling holds the current position. The reason when refused.

        A stopped robot or one in error is not enabled (baxter_emulator.cpp: ``enabled = data && !stopped``;
        baxter_interface's ``RobotEnable.enable`` resets first).
        """
        if enabled and (self.stopped or self.error):
            return (f"enable refused: the robot is {'stopped' if self.stopped else 'in error'} "
                    "(reset it first: /robot/set_super_reset)")
        if self.enabled and not enabled:
            self.hold_position()
        self.enabled = bool(enabled)
        return None

    def set_command_timeout(self, timeout_s: float) -> None:
        """Set the command timeout [s] (within ``COMMAND_TIMEOUT_RANGE_S``), as ``joint_command_timeout`` does.

        Bounded above too: a timeout of 1e300 s sent on the topic would have switched off this second line of
        defence, which the parameter of the same name could not.
        """
        timeout_s = float(timeout_s)
        lo, hi = COMMAND_TIMEOUT_RANGE_S
        if not np.isfinite(timeout_s) or not lo <= timeout_s <= hi:
            raise ConfigError(f"command timeout: expected a time in [{lo:g}, {hi:g}] s, got {timeout_s}")
        self.command_timeout_s = timeout_s

    def schedule_payload_change(self, time_s: float, mass: float) -> None:
        """Change the payload to ``mass`` [kg] at sim time ``time_s`` [s] (checked each physics step)."""
        self._payload_change = (float(time_s), float(mass))

    @property
    def time(self) -> float:
        """[s] simulated time."""
        return self.backend.time

    def command_velocity(self, qd_des: np.ndarray) -> None:
        """Enter velocity mode towards ``qd_des`` [rad/s] (7,), clamped to the velocity limits, held."""
        qd_des = joint_vector(qd_des, "qd_des")
        self.qd_des = np.clip(qd_des, -QD_LIMITS, QD_LIMITS)
        self.mode = VELOCITY
        self.last_command_t = self.time

    def command_torque(self, tau: np.ndarray) -> np.ndarray:
        """Enter torque mode with ``tau`` [N·m] (7,), held until the next command; returns it clamped.

        With ``bridge_safe_cmd`` (the bridge's conversion) the values become a velocity command instead.
        """
        tau = joint_vector(tau, "tau")
        if self.settings.bridge_safe_cmd:
            self.command_velocity(tau)
            return self.qd_des
        lim = self.settings.torque_limits
        self.tau_cmd = np.clip(tau, -lim, lim)
        self.mode = TORQUE
        self.last_command_t = self.time
        return self.tau_cmd

    def command_position(self, q_des: np.ndarray, raw: bool = False) -> None:
        """Enter position mode moving to ``q_des`` [rad] (7,) at the speed ratio's bound, then holding it.

        ``raw`` (RAW_POSITION_MODE): the servo's setpoint is ``q_des`` at once, no speed bound (baxter_interface
        ``set_joint_positions(raw=True)`` bypasses the robot's smoothing and collision avoidance).
        """
        q_des = joint_vector(q_des, "q_des")
        if self.mode != POSITION:
            self.q_servo = self.backend.state()[0].copy()  # from where the arm is, not an old setpoint
        if raw:
            self.q_servo = q_des.copy()
        self.q_des = q_des
        self.mode = POSITION
        self.last_command_t = self.time

    def hold_position(self) -> None:
        """Leave torque mode and hold the current position (the robot's command-timeout behaviour)."""
        self.q_des = self.backend.state()[0].copy()
        self.q_servo = self.q_des.copy()
        self.mode = POSITION

    def set_speed_ratio(self, ratio: float) -> None:
        """Set the position-mode speed ratio (0–1 of the velocity limits), as ``set_speed_ratio`` does."""
        ratio = float(ratio)
        if not 0.0 <= ratio <= 1.0:  # also refuses NaN
            raise ConfigError(f"speed ratio: expected a value in [0, 1], got {ratio}")
        self.speed_ratio = ratio
        self._servo_reach = (ratio * self.backend.dt) * QD_LIMITS  # [rad] (7,) setpoint travel per physics step

    def physics_step(self) -> None:
        """Advance one physics step with the held command, gravity compensation and friction."""
        if self._payload_change is not None and self.backend.time >= self._payload_change[0] - 1e-12:
            self.set_payload(self._payload_change[1])
            self._payload_change = None
        t = self.backend.time
        if self.mode in (TORQUE, VELOCITY) and t - self.last_command_t > self.command_timeout_s:
            left = self.mode
            self.hold_position()
            self.timeouts += 1
            self.events.append(f"no joint command for {self.command_timeout_s:g} s: leaving {left} mode, "
                               "holding position")
        q, qd = self._views()  # read-only views of the engine's state (nothing below keeps them)
        s = self.settings
        if s is not self._friction_for:  # settings can be replaced at run time (the sim node's live parameters)
            self._friction_for, self._neg_c1 = s, -s.friction_c1
        self.gravity_compensation = s.gravity_compensation and (t - self.last_suppress_t > SUPPRESS_WINDOW_S)
        zero_g = self.cuff_grasped and t - self.last_cuff_suppress_t > CUFF_SUPPRESS_WINDOW_S
        if zero_g:
            tau = np.zeros(N_JOINTS)  # the cuff's zero-g mode: gravity compensation only (added below)
        elif self.mode == TORQUE:
            tau = self.tau_cmd.copy()
        elif self.mode == VELOCITY:
            tau = VELOCITY_KV * (self.qd_des - qd)
        else:
            d = self.q_des - self.q_servo  # [rad] (7,) the setpoint's way to the target
            np.clip(d, -self._servo_reach, self._servo_reach, out=d)
            self.q_servo += d
            tau = POSITION_KP * (self.q_servo - q) - POSITION_KD * qd
        if self.gravity_compensation or self.mode != TORQUE or zero_g:
            tau = tau + self.gravity(q)
        lim = s.motor_limits
        if (np.abs(tau) > lim).any():  # the actuator limit acts on the motor's total torque
            tau = np.clip(tau, -lim, lim)
            self.saturated_steps += 1
        self.tau_applied = tau
        friction = self._neg_c1 * np.tanh(s.friction_c2 * qd)  # eq. 2: −c1 tanh(c2 q̇) (−c1 exact, kept)
        self.backend.step(tau + friction)

    def advance(self, duration: float) -> None:
        """Run ``duration`` [s] of physics (rounded to whole physics steps)."""
        n = int(round(duration / self.backend.dt))
        for _ in range(n):
            self.physics_step()

    def true_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q [rad], q̇ [rad/s]) without measurement noise."""
        return self.backend.state()

    def measure(self) -> tuple[np.ndarray, np.ndarray]:
        """(q [rad], q̇ [rad/s]) with the configured white measurement noise."""
        q, qd = self.backend.state()
        s = self.settings
        if s.noise_q_std > 0:
            q = q + self.rng.normal(0.0, s.noise_q_std, N_JOINTS)
        if s.noise_qd_std > 0:
            qd = qd + self.rng.normal(0.0, s.noise_qd_std, N_JOINTS)
        return q, qd

    def set_payload(self, mass: float) -> None:
        """Change the end-effector payload [kg] (unknown to the controller and to g_robot)."""
        self.backend.set_payload(mass)
