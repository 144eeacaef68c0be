"""Time-delay estimation control (TDE / TDC), the "model-free control" (MFC) competitor of the paper.

Write the arm as ``M̄·q̈ + N(q, q̇, q̈) = τ`` with a constant diagonal M̄ and N collecting
everything else (the rest of M(q)·q̈, Coriolis, gravity, friction, payload). TDE estimates N
from the previous sample, N̂_k = τ_{k−1} − M̄·q̈_{k−1}, and cancels it::

    τ_k = M̄·(q̈_r + K_D·ė + K_P·e) + τ_{k−1} − M̄·q̈_{k−1}              (TDE law)
    q̈_{k−1} = (q̇_k − q̇_{k−1}) / T                                  (backward difference)

τ_{k−1} is the torque the robot actually received on [t_{k−1}, t_k]: the command after the
output clamp (the robot clamps with the same limits). Under the zero-order hold, the backward
difference of the *measured* q̇ is exactly the mean acceleration over that period, so N̂_k is
the mean of N over the last period: it lags by one period T and amplifies velocity noise by
√2/T (the two drawbacks the paper points out). The law is model-free: it needs no g(q) and
works the same with or without the robot's own gravity compensation (that compensation is
simply part of what N̂ absorbs).

Stability. (i) The torque-estimate recursion e_τ,k = (I − M̄·M⁻¹)·e_τ,k−1 + ΔN needs every
eigenvalue λ of ``M̄·M(q)⁻¹`` in (0, 2). On Baxter's arm the strong S0–E0 coupling makes
``M̄ = diag(M(q0))`` violate this (λ up to 10.6 along the pick-and-place), so M̄ is scaled:
``M̄ = c·diag(M(q0))`` with c = :data:`MBAR_SCALE` = 0.17, 10 % below the bound 2/λ_max = 0.188.
(ii) Along an eigen-direction with small c·λ (λ_min ≈ 0.42, so c·λ ≈ 0.07), TDE acts as a
first-order lag of time constant T/(c·λ) ≈ 0.14 s on the commanded acceleration, which a
fast PD destabilises. The linearised 100 Hz loop (arm as a double integrator M(q)·q̈ = τ
with ZOH, postures along the pick-and-place, c = 0.17) has spectral radius 0.98 / 0.99 /
1.07 / 1.21 for ωn = 7 / 10 / 14 / 20 rad/s (1.003 at ωn = 7 with a 2 kg payload, where
friction's damping keeps the simulated loop stable), so the default error dynamics
are slower, ωn = 7 rad/s critically damped (K_P = 49 1/s², K_D = 14 1/s). The choice came
from a grid c ∈ {0.12, 0.15, 0.17, 0.19} × ωn ∈ {5, 7, 10, 14, 20} rad/s on the nominal,
2 kg-payload, noisy (q 2e-4 rad, q̇ 0.02 rad/s) and 1.5× faster scenarios at 100 Hz (worst
max|e| after 1.5 s with the defaults: 0.44°, 1.05°, 0.41°, 0.90°).

The defaults are for 100 Hz. At 1 kHz the same M̄ tracks to 0.05° but S0/E0 chatter
(RMS dτ/dt ≈ 10⁴ N·m/s: the stiff Coulomb-friction slope c1·c2 acts within one period);
c = 0.1 is smooth there (0.08°, ωn = 7). The scenario's ``tde.*`` parameters set them (:mod:`baxter_dac.assembly`).
"""

from __future__ import annotations

import numpy as np

from baxter_dac.controllers.base import Controller, saturate
from baxter_dac.controllers.defaults import MBAR_SCALE, TDE_KD, TDE_KP, TDE_OMEGA_N  # noqa: F401 (re-exported)
from baxter_model.errors import ConfigError
from baxter_model.joints import N_JOINTS, TORQUE_LIMITS, joint_vector, per_joint


def default_mbar(model: object, q0: object, scale: float = MBAR_SCALE) -> np.ndarray:
    """M̄ = scale · diag(M(q0)) [kg·m²] (7,) from an ``ArmModel`` at the start posture q0 [rad] (7,).

    With ``scale = 0.17`` the eigenvalues of M̄·M(q)⁻¹ stay within ≈ [0.07, 1.81] along the
    default pick-and-place (``scale = 1`` gives up to ≈ 10.6: unstable TDE).
    """
    s = float(scale)
    if not np.isfinite(s) or s <= 0:
        raise ConfigError(f"mbar_scale: expected a positive number, got {scale!r}")
    return s * np.diag(model.mass_matrix(q0))


class TimeDelayEstimationController(Controller):
    """Decentralized time-delay estimation control (the module docstring gives the law).

    Args:
        mbar: [kg·m²] (7,) positive constant diagonal inertia M̄ (see :func:`default_mbar`).
        kp: [1/s²] (7,) or scalar, K_P of the desired error dynamics ë + K_D ė + K_P e = 0.
        kd: [1/s] (7,) or scalar, K_D.
        torque_limits: [N·m] (7,) output clamp (the applied τ_{k−1} is the clamped one).

    Raises:
        ConfigError: non-positive M̄ or negative gains.

    """

    name = "tde"

    def __init__(
        self,
        mbar: object,
        kp: object = TDE_KP,
        kd: object = TDE_KD,
        torque_limits: object = TORQUE_LIMITS,
    ) -> None:
        """Create the controller (see the class docstring for the arguments)."""
        super().__init__(torque_limits)
        self.mbar = joint_vector(mbar, "mbar")
        if np.any(self.mbar <= 0):
            raise ConfigError(f"mbar: expected 7 positive inertias [kg·m²], got {self.mbar.tolist()}")
        self.kp = per_joint(kp, "kp")
        self.kd = per_joint(kd, "kd")
        if np.any(self.kp < 0) or np.any(self.kd < 0):
            raise ConfigError("kp, kd: expected values >= 0")
        self.reset()

    def reset(self) -> None:
        """Forget the previous sample: τ_{−1} = 0 and q̈_{−1} = 0 (first step is M̄·(q̈_r + PD) only)."""
        self._tau_prev = np.zeros(N_JOINTS)  # [N·m] applied (clamped) torque of the last period
        self._qd_prev: np.ndarray | None = None  # [rad/s] measured q̇ of the last sample
        self.qdd_est = np.zeros(N_JOINTS)
        self.n_hat = np.zeros(N_JOINTS)
        self.e = np.zeros(N_JOINTS)
        self.ed = np.zeros(N_JOINTS)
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
        """τ_k = M̄(q̈_r + K_D ė + K_P e) + τ_{k−1} − M̄ q̈_{k−1}; returns τ_k [N·m] (7,) clamped."""
        e = q_r - q
        ed = qd_r - qd
        if self._qd_prev is None:
            qdd_prev = np.zeros(N_JOINTS)
        else:
            qdd_prev = (qd - self._qd_prev) / dt  # [rad/s²] backward difference
        n_hat = self._tau_prev - self.mbar * qdd_prev  # [N·m] N̂_k = τ_{k−1} − M̄ q̈_{k−1}
        tau = self.mbar * (qdd_r + self.kd * ed + self.kp * e) + n_hat
        tau_cmd, self.saturated = saturate(tau, self.torque_limits)
        self._tau_prev = tau_cmd
        self._qd_prev = qd
        self.qdd_est, self.n_hat, self.e, self.ed = qdd_prev, n_hat, e, ed
        return tau_cmd

    def signals(self) -> dict[str, np.ndarray]:
        """Last e [rad], ė [rad/s], estimated q̈_{k−1} [rad/s²] and N̂ [N·m], each (7,)."""
        return {"e": self.e.copy(), "ed": self.ed.copy(), "qdd_est": self.qdd_est.copy(),
                "n_hat": self.n_hat.copy()}
