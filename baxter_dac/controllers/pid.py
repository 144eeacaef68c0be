"""Decentralized PID in the effort-mode form of ros2_control, with eq. 23 gains."""

from __future__ import annotations

import dataclasses

import numpy as np

from baxter_dac.controllers.base import Controller
from baxter_model.errors import ConfigError
from baxter_model.joints import N_JOINTS, TORQUE_LIMITS, per_joint

ANTI_WINDUP_MODES = ("none", "conditional_integration")


@dataclasses.dataclass(frozen=True)
class PidGains:
    """Per-joint PID gains, each (7,).

    Attributes:
        kp: [N·m/rad] proportional gain.
        ki: [N·m/(rad·s)] integral gain.
        kd: [N·m·s/rad] derivative gain (on ė = q̇_r − q̇).
        k_ff: [N·m·s/rad] velocity feed-forward gain on q̇_r (0: off).
        i_clamp: [N·m] bound on |ki·∫e| (inf: no clamp).

    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    k_ff: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    i_clamp: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))

    def __post_init__(self) -> None:
        """Validate: 7 values each, gains >= 0, i_clamp > 0 (inf allowed)."""
        for f in dataclasses.fields(self):
            raw = np.asarray(getattr(self, f.name), dtype=float)
            if f.name == "i_clamp":
                raw = np.where(np.isinf(raw), 1e300, raw)
            arr = per_joint(raw, f.name)
            if f.name == "i_clamp":
                arr = np.where(arr >= 1e300, np.inf, arr)
                if np.any(arr <= 0):
                    raise ConfigError(f"i_clamp: expected values > 0, got {arr.tolist()}")
            elif np.any(arr < 0):
                raise ConfigError(f"{f.name}: expected values >= 0, got {arr.tolist()}")
            object.__setattr__(self, f.name, arr)

    @classmethod
    def from_dac(cls, dac_gains: object, k_ff: object = 0.0, i_clamp: object = np.inf) -> PidGains:
        """PID equivalent to the DAC auxiliary signal f (eq. 23: KP=δp3+ρp2, KI=δp2, KD=ρp3)."""
        kp, ki, kd = dac_gains.equivalent_pid()
        return cls(kp=kp, ki=ki, kd=kd, k_ff=per_joint(k_ff, "k_ff"), i_clamp=i_clamp)


class PidController(Controller):
    """Decentralized PID, one per joint, as ros2_control's effort-mode trajectory controller.

    u = k_ff·q̇_r + kp·e + ki·∫e dt + kd·ė,  with e = q_r − q, ė = q̇_r − q̇.

    The integral uses the trapezoidal rule (as the DAC, so that the DAC's f
    with only δ, ρ non-zero equals this PID with the eq. 23 gains, up to the
    constant −δ·p3·e(0)); its contribution ki·∫e is clamped to ±i_clamp.
    The output is clamped to ±torque_limits; with
    ``anti_windup="conditional_integration"`` the integral of a joint is not
    advanced on a step where that joint's unclamped output exceeds its limit.
    """

    name = "pid"

    def __init__(
        self,
        gains: PidGains,
        torque_limits: object = TORQUE_LIMITS,
        anti_windup: str = "conditional_integration",
    ) -> None:
        """Create the controller; ``anti_windup`` in ``ANTI_WINDUP_MODES``."""
        super().__init__(torque_limits)
        if not isinstance(gains, PidGains):
            raise ConfigError(f"gains: expected PidGains, got {type(gains).__name__}")
        if anti_windup not in ANTI_WINDUP_MODES:
            raise ConfigError(f"anti_windup: expected one of {ANTI_WINDUP_MODES}, got {anti_windup!r}")
        self.anti_windup = anti_windup
        self._conditional = anti_windup == "conditional_integration"
        self.set_gains(gains)
        self.reset()

    def reset(self) -> None:
        """Zero the integral and forget the previous error sample."""
        self._int_e = np.zeros(N_JOINTS)  # [rad·s] ∫e dt
        self._prev_e = None
        self.e = np.zeros(N_JOINTS)
        self.ed = np.zeros(N_JOINTS)
        self.i_term = np.zeros(N_JOINTS)
        self.saturated = np.zeros(N_JOINTS, dtype=bool)

    def _limits_changed(self) -> None:
        self._neg_lim = -self.torque_limits

    def set_gains(self, gains: PidGains) -> None:
        """Replace the gains, keeping the integral."""
        if not isinstance(gains, PidGains):
            raise ConfigError(f"gains: expected PidGains, got {type(gains).__name__}")
        self.gains = gains
        g = gains
        with np.errstate(invalid="ignore"):  # [rad·s] bound on ∫e from |ki·∫e| <= i_clamp
            self._i_lim = np.where(g.ki > 0, g.i_clamp / np.where(g.ki > 0, g.ki, 1.0), np.inf)
        self._neg_i_lim = -self._i_lim
        self._neg_lim = -self.torque_limits

    def law(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """One control period; returns u [N·m] (7,) clamped to the torque limits."""
        g = self.gains
        e = q_r - q
        ed = qd_r - qd
        if self._prev_e is None:
            cand = self._int_e.copy()
        else:
            cand = self._int_e + 0.5 * dt * (e + self._prev_e)
        np.minimum(np.maximum(cand, self._neg_i_lim, out=cand), self._i_lim, out=cand)  # = clip(cand, −i_lim, i_lim)
        base = g.k_ff * qd_r + g.kp * e + g.kd * ed
        i_term = g.ki * cand
        u = base + i_term
        lim = self.torque_limits
        over = np.abs(u) > lim
        if over.any():
            if self._conditional:
                cand[over] = self._int_e[over]
                i_term = g.ki * cand
                u = base + i_term
                over = np.abs(u) > lim
            tau_cmd = np.minimum(np.maximum(u, self._neg_lim), lim)  # = clip(u, −lim, lim)
        else:
            tau_cmd = u
        self._int_e = cand
        self._prev_e = e
        self.e, self.ed = e, ed
        self.i_term = i_term
        self.saturated = over
        return tau_cmd

    def signals(self) -> dict[str, np.ndarray]:
        """Last e [rad], ė [rad/s] and integral term [N·m], each (7,)."""
        return {"e": self.e.copy(), "ed": self.ed.copy(), "i_term": self.i_term.copy()}
