"""Centralized model-based adaptive control of an unknown payload mass (Slotine–Li), the paper's own case.

The paper (Sec. 5, Fig. 9(b)) compares the DAC with "a simple centralized model-based adaptive
scheme to carry an unknown mass", the end-effector mass being the only unknown. This module is
that scheme in its standard form, the Slotine–Li adaptive controller restricted to the payload::

    e = q_r − q,  ė = q̇_r − q̇,  s = ė + Λ·e                       (sliding variable)
    q̇_s = q̇_r + Λ·e,  q̈_s = q̈_r + Λ·ė                             (reference velocity/acceleration)
    τ   = Y(q, q̇, q̇_s, q̈_s)·θ̂ + K_D·s  [− g_robot(q)]            (control law)
    dm̂/dt = Γ · y_pᵀ·s,  m̂ projected onto [m_min, m_max]            (adaptation law)

with ``Y·θ = M(q)·q̈_s + C(q, q̇)·q̇_s + g(q)`` (C the Christoffel-symbol Coriolis matrix, so
that Ṁ − 2C is skew-symmetric) and ``θ(m̂) = π_arm + m̂·π_unit``: π_arm the inertial parameters
of the arm's model without payload, π_unit those of a 1 kg payload at the gripper tip (a
solid sphere of radius ``baxter_model.urdf.PAYLOAD_RADIUS``, so its inertia is linear in the
mass too). The payload regressor column is ``y_p = Y·π_unit`` (7,). With V = ½sᵀMs +
½Γ⁻¹m̃², V̇ = −sᵀK_D s ≤ 0 (projection keeps V̇ ≤ 0), so s → 0 and e → 0.

Pinocchio gives the RNEA regressor ``Y_rnea(q, v, a)`` (``M a + C(q, v) v + g``). Because
C(q, x)·y is symmetric bilinear in (x, y) for the Christoffel C, the Slotine–Li regressor is
obtained by polarisation from three RNEA regressors::

    Y(q, q̇, q̇_s, q̈_s) = Y_rnea(q, 0, q̈_s) + ¼·[Y_rnea(q, q̇ + q̇_s, 0) − Y_rnea(q, q̇ − q̇_s, 0)]

(gravity appears once, in the first term). Armature (rotor inertia) adds ``armature·q̈_s``.
When the robot adds its own gravity compensation g_robot(q) (the arm's nominal g, no
payload), it is subtracted from τ, so only the payload's share m̂·g_p(q) is commanded.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_dac.controllers.base import Controller, saturate
from baxter_dac.controllers.ctc import FastDynamics
from baxter_model.errors import ConfigError
from baxter_model.joints import N_JOINTS, TORQUE_LIMITS, joint_vector, per_joint
from baxter_model.pinocchio_model import ArmModel

#: Default Λ [1/s]: bandwidth of e on the sliding surface s = ė + Λe = 0.
ACP_LAMBDA = 20.0
#: Default K_D = ACP_KD_RATE · M_eff(q0) [N·m·s/rad] (see :func:`default_kd`): s decays at ≈ ACP_KD_RATE [1/s].
ACP_KD_RATE = 40.0
#: Default adaptation gain Γ [kg²/(N·m·rad)]: on the pick-and-place m̂ reaches a 1 kg payload in ≈ 0.5 s
#: (overshoot to ≈ 1.5 kg at 0.2 s), then stays within 0.86–1.08 kg (friction biases it).
ACP_GAMMA = 20.0
#: Default projection bounds of m̂ [kg].
ACP_MASS_BOUNDS = (0.0, 5.0)


def unit_payload_parameters(model: object) -> np.ndarray:
    """π_unit (70,): inertial parameters added to the arm by a 1 kg payload at the gripper tip.

    Computed as ``dynamic_parameters()`` of the model rebuilt with ``payload_mass = 1`` minus
    those of ``model`` (which must have no payload); only the W2 block (the last 10) is non-zero.

    Raises:
        ConfigError: if ``model`` already carries a payload.

    """
    options = model.options
    if float(options.payload_mass) != 0.0:
        raise ConfigError("model: the adaptive controller's model must have no payload (it estimates it)")
    unit = ArmModel(dataclasses.replace(options, payload_mass=1.0))
    return unit.dynamic_parameters() - model.dynamic_parameters()


class AdaptivePayloadController(Controller):
    """Slotine–Li adaptive control of the payload mass only (the module docstring gives the laws).

    Args:
        model: the arm's model *without* payload (an ``ArmModel``); everything but the
            payload mass is taken as known.
        kd: [N·m·s/rad] (7,) or scalar, K_D > 0 (see :data:`ACP_KD_RATE` for the default).
        lam: [1/s] (7,) or scalar, Λ > 0.
        gamma: adaptation gain Γ >= 0 [kg²/(N·m·rad)] (0: fixed m̂ = m0).
        m0: [kg] initial estimate m̂(0).
        mass_bounds: [kg] (lo, hi) projection interval of m̂.
        robot_gravity_compensation: the robot adds g_robot(q) (then it is subtracted here).
        gravity_model: the robot's gravity model g_robot (an ``ArmModel``); default ``model``.
        torque_limits: [N·m] (7,) output clamp.

    Attributes:
        m_hat: [kg] current payload estimate.

    Raises:
        ConfigError: invalid gains or bounds, or a model that carries a payload.

    """

    name = "acp"

    def __init__(
        self,
        model: object,
        kd: object,
        lam: object = ACP_LAMBDA,
        gamma: float = ACP_GAMMA,
        m0: float = 0.0,
        mass_bounds: tuple[float, float] = ACP_MASS_BOUNDS,
        robot_gravity_compensation: bool = True,
        gravity_model: object | None = None,
        torque_limits: object = TORQUE_LIMITS,
    ) -> None:
        """Create the controller (see the class docstring for the arguments)."""
        super().__init__(torque_limits)
        self.kd = per_joint(kd, "kd")
        self.lam = per_joint(lam, "lam")
        if np.any(self.kd <= 0) or np.any(self.lam <= 0):
            raise ConfigError(f"kd, lam: expected values > 0, got {self.kd.tolist()}, {self.lam.tolist()}")
        self.gamma = float(gamma)
        lo, hi = (float(b) for b in mass_bounds)
        if not (np.isfinite(self.gamma) and self.gamma >= 0):
            raise ConfigError(f"gamma: expected a finite value >= 0, got {gamma!r}")
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo <= hi):
            raise ConfigError(f"mass_bounds: expected 0 <= lo <= hi, got {mass_bounds!r}")
        self.mass_bounds = (lo, hi)
        self.m0 = float(np.clip(float(m0), lo, hi))
        self.pi_arm = model.dynamic_parameters()  # (70,)
        self.pi_unit = unit_payload_parameters(model)  # (70,)
        self.dyn = FastDynamics(model)
        self.gravity_dyn = FastDynamics(gravity_model if gravity_model is not None else model)
        self.robot_gravity_compensation = bool(robot_gravity_compensation)
        self._zero = np.zeros(N_JOINTS)
        self.reset()

    def reset(self) -> None:
        """Restore m̂ = m0 and zero the logged signals."""
        self.m_hat = self.m0
        self.s = np.zeros(N_JOINTS)
        self.e = np.zeros(N_JOINTS)
        self.y_p = np.zeros(N_JOINTS)
        self.saturated = np.zeros(N_JOINTS, dtype=bool)

    def slotine_li_regressor(self, q: np.ndarray, qd: np.ndarray, qd_s: np.ndarray, qdd_s: np.ndarray) -> np.ndarray:
        """Y (7, 70) with ``Y·π = M(q) q̈_s + C(q, q̇) q̇_s + g(q)`` (armature excluded), by polarisation.

        Args:
            q: [rad] (7,); qd: [rad/s] (7,) measured; qd_s: [rad/s] (7,); qdd_s: [rad/s²] (7,).

        """
        d = self.dyn
        y_acc = d.regressor(q, self._zero, qdd_s)
        y_plus = d.regressor(q, qd + qd_s, self._zero)
        y_minus = d.regressor(q, qd - qd_s, self._zero)
        return y_acc + 0.25 * (y_plus - y_minus)

    def law(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """One period: adapt m̂ (explicit Euler + projection), then τ = Y θ̂ + K_D s; returns τ [N·m] (7,)."""
        e = q_r - q
        ed = qd_r - qd
        s = ed + self.lam * e
        qd_s = qd_r + self.lam * e
        qdd_s = qdd_r + self.lam * ed
        y = self.slotine_li_regressor(q, qd, qd_s, qdd_s)
        y_p = y @ self.pi_unit  # [N·m/kg] (7,) payload column
        lo, hi = self.mass_bounds
        self.m_hat = float(np.clip(self.m_hat + dt * self.gamma * float(y_p @ s), lo, hi))
        tau = y @ self.pi_arm + self.m_hat * y_p + self.dyn.armature * qdd_s + self.kd * s
        if self.robot_gravity_compensation:
            tau = tau - self.gravity_dyn.gravity(q)
        self.s, self.e, self.y_p = s, e, y_p
        tau_cmd, self.saturated = saturate(tau, self.torque_limits)
        return tau_cmd

    def signals(self) -> dict[str, np.ndarray]:
        """Last s [rad/s], e [rad], payload regressor y_p [N·m/kg] and m̂ [kg] (repeated), each (7,)."""
        return {"s": self.s.copy(), "e": self.e.copy(), "y_p": self.y_p.copy(),
                "m_hat": np.full(N_JOINTS, self.m_hat)}


def default_kd(model: object, q0: object, rate: float = ACP_KD_RATE) -> np.ndarray:
    """K_D = rate · M_eff(q0) [N·m·s/rad] (7,), M_eff,i = 1 / (M(q0)⁻¹)_ii.

    M_eff,i is the inertia joint i feels when the other joints are free (for E0 it is 6×
    smaller than M_ii, because of the S0–E0 coupling). Scaling K_D by it makes
    K_D,i·T/M_eff,i = rate·T the same on every joint (0.4 at 100 Hz with rate = 40 1/s),
    inside the zero-order-hold stability margin; scaling by M_ii instead makes S0/E0
    chatter from rate ≈ 25 1/s on. Λ = 20 1/s and rate = 40 1/s come from a small grid
    (Λ ∈ {10, 20, 30} × rate ∈ {30, 45, 60}, then Γ ∈ {5, 20, 50}) on the nominal, 2 kg,
    noisy, 1.5× faster and doubled-friction scenarios: Λ = 30 or rate = 60 track a little
    better but raise the torque noise; 40 sits between the grid's 30 and 45 for margin.
    """
    m = model.mass_matrix(joint_vector(q0, "q0"))
    return float(rate) / np.diag(np.linalg.inv(m))
