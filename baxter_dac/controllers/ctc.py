"""Computed-torque control (CTC, inverse dynamics + PD), the centralized model-based baseline.

The control law (Craig/Spong "computed torque", feedback linearisation)::

    q̈_cmd = q̈_r + Kd·ė + Kp·e [+ Ki·∫e dt],        e = q_r − q, ė = q̇_r − q̇
    τ     = M̂(q)·q̈_cmd + Ĉ(q, q̇)·q̇ + ĝ(q)          (Pinocchio RNEA of the controller's model)
    τ_cmd = τ − g_robot(q)   if the robot adds its own gravity compensation g_robot

With an exact model, the closed loop is e¨ + Kd·ė + Kp·e (+ Ki∫e) = 0 for every joint; the
controller's model may be wrong (``ArmModel(...).scaled(1.2)``, no payload) to express model error.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from baxter_dac.controllers.base import Controller, saturate
from baxter_dac.controllers.defaults import CTC_KD, CTC_KP, CTC_OMEGA_N  # noqa: F401 (re-exported)
from baxter_model.errors import ConfigError, ModelError
from baxter_model.joints import JOINT_NAMES, N_JOINTS, TORQUE_LIMITS, per_joint


class FastDynamics:
    """Unchecked fast path to the rigid-body terms of an :class:`~baxter_model.pinocchio_model.ArmModel`.

    ``ArmModel``'s methods validate and copy every input (~15 µs per call); a controller
    step already validates its inputs once (``Controller._inputs``), so this class calls
    Pinocchio directly (~1-4 µs per call) on (7,) float arrays in ``JOINT_NAMES`` order.
    It owns its own ``pinocchio.Data``, so it does not disturb the wrapped model's.

    Args:
        arm: the model (an ``ArmModel``: its ``model`` attribute is the ``pinocchio.Model``).

    Attributes:
        armature: [kg·m²] (7,) rotor inertia (part of ``rnea``, not of ``regressor``).

    Raises:
        ModelError: if the Pinocchio model does not have exactly the seven arm joints.

    """

    def __init__(self, arm: object) -> None:
        """Map the joints of ``arm.model`` by name and allocate a private ``pinocchio.Data``."""
        model = getattr(arm, "model", None)
        if not isinstance(model, pin.Model):
            raise ModelError(f"model: expected an ArmModel (with a pinocchio.Model), got {type(arm).__name__}")
        if model.nq != N_JOINTS or model.nv != N_JOINTS:
            raise ModelError(f"model: expected a {N_JOINTS}-DoF arm, got nq={model.nq}, nv={model.nv}")
        jids = [model.getJointId(n) for n in JOINT_NAMES]
        self._iv = np.array([model.joints[j].idx_v for j in jids], dtype=int)
        iq = np.array([model.joints[j].idx_q for j in jids], dtype=int)
        self._identity = bool(np.array_equal(self._iv, np.arange(N_JOINTS)) and np.array_equal(iq, self._iv))
        self._cols = np.concatenate([np.arange(10 * (j - 1), 10 * j) for j in jids])
        self.model = model
        self.data = model.createData()
        self.armature = np.array(model.armature)[self._iv]

    def _map(self, x: np.ndarray) -> np.ndarray:
        if self._identity:
            return x
        out = np.zeros(N_JOINTS)
        out[self._iv] = x
        return out

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q) [N·m] (7,), armature included; inputs [rad], [rad/s], [rad/s²]."""
        tau = pin.rnea(self.model, self.data, self._map(q), self._map(qd), self._map(qdd))
        return tau if self._identity else tau[self._iv]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) [N·m] (7,) for q [rad] (7,)."""
        g = pin.computeGeneralizedGravity(self.model, self.data, self._map(q))
        return g if self._identity else g[self._iv]

    def regressor(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Y (7, 70) with ``rnea(q, q̇, q̈) = Y·π + armature·q̈`` (π: ``ArmModel.dynamic_parameters()``)."""
        y = pin.computeJointTorqueRegressor(self.model, self.data, self._map(q), self._map(qd), self._map(qdd))
        return y if self._identity else np.asarray(y)[self._iv][:, self._cols]


class ComputedTorqueController(Controller):
    """Computed-torque control with the controller's own (possibly wrong) model.

    Implements, per control period (see the module docstring)::

        q̈_cmd = q̈_r + Kd·ė + Kp·e + Ki·∫e dt
        τ_cmd = RNEA_model(q, q̇, q̈_cmd) − [robot_gravity_compensation]·g_robot(q)

    ``∫e`` uses the trapezoidal rule (as the PID and the DAC), with conditional integration
    while a joint saturates. With ``Kp = ωn²``, ``Kd = 2ωn`` the (exact-model, continuous)
    error dynamics are critically damped with natural frequency ωn; the defaults are
    ωn = :data:`CTC_OMEGA_N` = 20 rad/s, i.e. Kp = 400 1/s², Kd = 40 1/s, Ki = 0 (at 100 Hz,
    ωn·T = 0.2, well inside the zero-order-hold stability region).

    Args:
        model: the controller's model (an ``ArmModel``; may be ``scaled`` or lack the payload).
        kp: [1/s²] (7,) or scalar, acceleration-level proportional gain.
        kd: [1/s] (7,) or scalar, acceleration-level derivative gain.
        ki: [1/s³] (7,) or scalar, acceleration-level integral gain (0: off).
        robot_gravity_compensation: the robot adds g_robot(q) to every command (the
            scenario's ``gravity_compensation``); then g_robot is subtracted here so that
            gravity is not compensated twice.
        gravity_model: the robot's own gravity model g_robot (an ``ArmModel``, normally the
            nominal arm without payload); default: ``model``.
        torque_limits: [N·m] (7,) output clamp.
        anti_windup: freeze ∫e of a joint on a step where its unclamped τ exceeds the limit.

    Raises:
        ConfigError: negative gains.
        ModelError: ``model`` is not a 7-joint arm model.

    """

    name = "ctc"

    def __init__(
        self,
        model: object,
        kp: object = CTC_KP,
        kd: object = CTC_KD,
        ki: object = 0.0,
        robot_gravity_compensation: bool = True,
        gravity_model: object | None = None,
        torque_limits: object = TORQUE_LIMITS,
        anti_windup: bool = True,
    ) -> None:
        """Create the controller (see the class docstring for the arguments)."""
        super().__init__(torque_limits)
        self.kp = per_joint(kp, "kp")
        self.kd = per_joint(kd, "kd")
        self.ki = per_joint(ki, "ki")
        for n in ("kp", "kd", "ki"):
            if np.any(getattr(self, n) < 0):
                raise ConfigError(f"{n}: expected values >= 0, got {getattr(self, n).tolist()}")
        self.dyn = FastDynamics(model)
        self.gravity_dyn = FastDynamics(gravity_model if gravity_model is not None else model)
        self.robot_gravity_compensation = bool(robot_gravity_compensation)
        self.anti_windup = bool(anti_windup)
        self.reset()

    def reset(self) -> None:
        """Zero the error integral and forget the previous sample."""
        self._int_e = np.zeros(N_JOINTS)  # [rad·s]
        self._prev_e: np.ndarray | None = None
        self.e = np.zeros(N_JOINTS)
        self.ed = np.zeros(N_JOINTS)
        self.qdd_cmd = np.zeros(N_JOINTS)
        self.saturated = np.zeros(N_JOINTS, dtype=bool)

    def law(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """One period: q̈_cmd, then τ = RNEA(q, q̇, q̈_cmd) − g_robot(q); returns τ [N·m] (7,) clamped."""
        e = q_r - q
        ed = qd_r - qd
        cand = self._int_e if self._prev_e is None else self._int_e + 0.5 * dt * (e + self._prev_e)
        base = qdd_r + self.kd * ed + self.kp * e
        qdd_cmd = base + self.ki * cand
        tau = self.dyn.rnea(q, qd, qdd_cmd)
        if self.robot_gravity_compensation:
            tau = tau - self.gravity_dyn.gravity(q)
        over = np.abs(tau) > self.torque_limits
        if self.anti_windup and np.any(over & (self.ki > 0)):
            cand = cand.copy()
            cand[over] = self._int_e[over]
            qdd_cmd = base + self.ki * cand
            tau = self.dyn.rnea(q, qd, qdd_cmd)
            if self.robot_gravity_compensation:
                tau = tau - self.gravity_dyn.gravity(q)
        self._int_e = cand
        self._prev_e = e
        self.e, self.ed, self.qdd_cmd = e, ed, qdd_cmd
        tau_cmd, self.saturated = saturate(tau, self.torque_limits)
        return tau_cmd

    def signals(self) -> dict[str, np.ndarray]:
        """Last e [rad], ė [rad/s] and commanded acceleration q̈_cmd [rad/s²], each (7,)."""
        return {"e": self.e.copy(), "ed": self.ed.copy(), "qdd_cmd": self.qdd_cmd.copy()}
