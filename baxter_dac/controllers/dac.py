"""Model-free decentralized adaptive controller (DAC) of the paper, eq. 5 and 22.

Besides the paper's law, two standard robustness modifications of adaptive control, both off by
default (so the default is the paper's law, unchanged): σ-modification (leakage of the integrals
back to the initial values, Ioannou & Kokotovic 1983) and projection of f, k1, k2, z1, z2 into
bounds (Ioannou & Sun, *Robust Adaptive Control*, 1996, Sec. 8.5). Hand-written here (no library
implements this law); the step is plain numpy on preallocated (5, 7) buffers.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from baxter_dac.controllers.base import Controller
from baxter_model.errors import ConfigError, NonFiniteError
from baxter_model.joints import N_JOINTS, TORQUE_LIMITS, per_joint

#: Gain names in the order of the paper's Table 2, then the initial values of eq. 22.
GAIN_NAMES = (
    "p2", "p3", "delta", "rho", "alpha1", "beta1", "alpha2", "beta2",
    "gamma1", "lambda1", "gamma2", "lambda2",
)
INITIAL_NAMES = ("f0", "k1_0", "k2_0", "z1_0", "z2_0")
#: Robustness options (off by default): leakage rates σ and bounds of f, k1, k2, z1, z2.
SIGMA_NAMES = ("sigma_f", "sigma_k1", "sigma_k2", "sigma_z1", "sigma_z2")
BOUND_NAMES = ("f_max", "k1_max", "k2_max", "z1_max", "z2_max")
ROBUST_NAMES = SIGMA_NAMES + BOUND_NAMES
#: A bound at or above this value is "off" (the ROS parameter files cannot hold inf).
BOUND_OFF = 1e9


@dataclasses.dataclass(frozen=True)
class DacGains:
    """Per-joint DAC parameters, each a (7,) array (paper Table 2 symbols).

    ``p2, p3`` weight the error in r = p2·e + p3·ė; ``delta, rho`` drive f;
    ``alpha1, beta1`` k1; ``alpha2, beta2`` k2; ``gamma1, lambda1`` z1;
    ``gamma2, lambda2`` z2 (eq. 22). ``f0 … z2_0`` are the initial values
    f(0), k1(0), k2(0), z1(0), z2(0) (default 0, Sec. 4 step 1).

    Robustness (not in the paper; defaults leave the paper's law unchanged):
    ``sigma_f, sigma_k1, sigma_k2, sigma_z1, sigma_z2`` [1/s] leak the integral of
    f, k1, k2, z1, z2 back to 0, i.e. its adapted part back to its initial value,
    with time constant 1/σ (0: off);
    ``f_max, k1_max, k2_max, z1_max, z2_max`` bound |f|, |k1|, |k2|, |z1|, |z2|
    (units of f … z2; inf, or any value >= ``BOUND_OFF``: off).
    """

    p2: np.ndarray
    p3: np.ndarray
    delta: np.ndarray
    rho: np.ndarray
    alpha1: np.ndarray
    beta1: np.ndarray
    alpha2: np.ndarray
    beta2: np.ndarray
    gamma1: np.ndarray
    lambda1: np.ndarray
    gamma2: np.ndarray
    lambda2: np.ndarray
    f0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    k1_0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    k2_0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    z1_0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    z2_0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    sigma_f: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    sigma_k1: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    sigma_k2: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    sigma_z1: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    sigma_z2: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_JOINTS))
    f_max: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))
    k1_max: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))
    k2_max: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))
    z1_max: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))
    z2_max: np.ndarray = dataclasses.field(default_factory=lambda: np.full(N_JOINTS, np.inf))

    def __post_init__(self) -> None:
        """Validate every field: 7 finite values (bounds: > 0, inf allowed); rates, weights and σ >= 0."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in BOUND_NAMES:
                raw = np.asarray(value, dtype=float)
                arr = per_joint(np.where(np.isposinf(raw), BOUND_OFF, raw), f.name)
                if np.any(arr <= 0):
                    raise ConfigError(f"{f.name}: expected values > 0, got {arr.tolist()}")
                arr = np.where(arr >= BOUND_OFF, np.inf, arr)
            else:
                arr = per_joint(value, f.name)
                if (f.name in GAIN_NAMES or f.name in SIGMA_NAMES) and np.any(arr < 0):
                    raise ConfigError(f"{f.name}: expected values >= 0, got {arr.tolist()}")
            object.__setattr__(self, f.name, arr)
        for bound, init in zip(BOUND_NAMES, INITIAL_NAMES, strict=True):
            b, v = getattr(self, bound), getattr(self, init)
            if np.any(np.abs(v) > b):
                raise ConfigError(f"{bound}: expected bounds >= |{init}|, got {b.tolist()} for {v.tolist()}")

    @property
    def leaky(self) -> bool:
        """True if σ-modification is on for some joint."""
        return bool(any(np.any(getattr(self, n) > 0) for n in SIGMA_NAMES))

    @property
    def projected(self) -> bool:
        """True if some bound of f, k1, k2, z1, z2 is on."""
        return bool(any(np.any(np.isfinite(getattr(self, b))) for b in BOUND_NAMES))

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> DacGains:
        """Build from a mapping ``name -> 7 values``; unknown names raise ConfigError."""
        known = set(GAIN_NAMES) | set(INITIAL_NAMES) | set(ROBUST_NAMES)
        unknown = sorted(set(values) - known)
        if unknown:
            raise ConfigError(f"DAC gains: unknown names {unknown}; expected {sorted(known)}")
        missing = [n for n in GAIN_NAMES if n not in values]
        if missing:
            raise ConfigError(f"DAC gains: missing {missing}")
        return cls(**{k: values[k] for k in values})

    def scaled(self, factor: float) -> DacGains:
        """Copy with every adaptation rate (not p2, p3, not σ or the bounds) multiplied by ``factor``."""
        keep = {"p2", "p3"}
        return dataclasses.replace(
            self, **{n: getattr(self, n) * factor for n in GAIN_NAMES if n not in keep}
        )

    def equivalent_pid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """PID gains equivalent to the auxiliary signal f, eq. 23.

        Returns:
            ``(kp, ki, kd)`` with KP = δ·p3 + ρ·p2, KI = δ·p2, KD = ρ·p3, each (7,).

        """
        kp = self.delta * self.p3 + self.rho * self.p2
        ki = self.delta * self.p2
        kd = self.rho * self.p3
        return kp, ki, kd


#: Paper Table 2 ("Controller parameters for simulation and experiment").
TABLE2 = DacGains(
    p2=[1, 1, 1, 1, 1, 1, 1],
    p3=[0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3],
    delta=[30, 60, 40, 30, 7, 40, 2],
    rho=[30, 60, 40, 30, 7, 6, 2],
    alpha1=[6000, 6000, 6000, 6000, 10200, 102000, 1200],
    beta1=[600, 600, 600, 600, 1020, 10200, 120],
    alpha2=[6, 6, 6, 6, 6, 6, 6],
    beta2=[0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6],
    gamma1=[60, 60, 60, 60, 60, 60, 60],
    lambda1=[6, 6, 6, 6, 6, 6, 6],
    gamma2=[60, 60, 60, 60, 60, 60, 60],
    lambda2=[6, 6, 6, 6, 6, 6, 6],
)


class _Frame:
    """One set of step buffers (the controller keeps two: the committed step and the one being computed)."""

    __slots__ = ("mult", "r", "s", "integral", "sig", "prod", "tau", "abs_tau", "tmp", "views")

    def __init__(self) -> None:
        self.mult = np.ones((5, N_JOINTS))  # [1, e, ė, q̇_r, q̈_r]: row 0 stays 1
        self.r = np.zeros(N_JOINTS)  # [rad/s] r = p2·e + p3·ė
        self.s = np.zeros((5, N_JOINTS))  # integrands [r, r·e, r·ė, r·q̇_r, r·q̈_r]
        self.integral = np.zeros((5, N_JOINTS))  # trapezoid ∫ of s
        self.sig = np.zeros((5, N_JOINTS))  # [f, k1, k2, z1, z2]
        self.prod = np.zeros((5, N_JOINTS))  # sig · mult, the terms of eq. 5
        self.tau = np.zeros(N_JOINTS)  # [N·m] unclamped T of eq. 5
        self.abs_tau = np.zeros(N_JOINTS)  # [N·m] |T|, then |T| − limit
        self.tmp = np.zeros((5, N_JOINTS))
        rows = {"f": self.sig[0], "k1": self.sig[1], "k2": self.sig[2], "z1": self.sig[3], "z2": self.sig[4],
                "r": self.r, "e": self.mult[1], "ed": self.mult[2]}
        self.views = {}
        for name, row in rows.items():
            view = row.view()
            view.flags.writeable = False  # the buffer stays writable for the step; the view handed out is not
            self.views[name] = view


class DecentralizedAdaptiveController(Controller):
    """Seven independent SISO adaptive controllers, eq. 5 with the laws of eq. 22.

    For each joint i, with e = q_r − q, ė = q̇_r − q̇ and r = p2·e + p3·ė:

    * eq. 22: f  = f(0)  + δ ∫ r dt        + ρ r
      k1 = k1(0) + α1 ∫ r·e dt    + β1 r·e
      k2 = k2(0) + α2 ∫ r·ė dt    + β2 r·ė
      z1 = z1(0) + γ1 ∫ r·q̇_r dt  + λ1 r·q̇_r
      z2 = z2(0) + γ2 ∫ r·q̈_r dt  + λ2 r·q̈_r
    * eq. 5:  T = f + k1·e + k2·ė + z1·q̇_r + z2·q̈_r

    The integrals use the trapezoidal rule over the samples (Sec. 3.1, last
    paragraph): the first call to ``step`` after ``reset`` is t = 0, where all
    integrals are zero; each later call adds dt·(s_k + s_{k−1})/2.

    Saturation and anti-windup: T is clamped to ±``torque_limits`` (50 N·m
    joints 1-4, 15 N·m joints 5-7). On a step where joint i's unclamped T
    exceeds its limit, that joint's five integrals are *not* advanced
    (conditional integration); the proportional parts (ρ r, β1 r·e, ...) still
    act, and the trapezoid's previous sample is still updated so integration
    resumes cleanly once the joint leaves saturation. Set
    ``anti_windup=False`` to integrate regardless (the paper's plain law).

    Robustness (off by default, see :class:`DacGains`): with σ > 0 an
    integral I obeys dI/dt = s − σ·I (σ of its signal), discretised as
    I_k = e^(−σ·dt)·I_(k−1) + dt·(s_k + s_(k−1))/2, so the adapted parts forget
    with time constant 1/σ and cannot drift without bound under noise. With a
    bound X_max on a signal X ∈ {f, k1, k2, z1, z2}, the integral state is
    projected so that X(0) + rate·I stays within ±X_max, and X itself (with
    its proportional part) is clipped to ±X_max before eq. 5. A saturated
    joint's integrals stay frozen (no leakage either) while it saturates.

    Two entry points: :meth:`step` checks its inputs (cheaply when they are
    already (7,) float64 arrays); :meth:`law` is the fast path
    for a loop that validated its inputs once where they were converted.
    Both refuse (NonFiniteError, state kept) a step whose output is not finite.
    The gain matrices are built once, in the constructor and in :meth:`set_gains`.
    """

    name = "dac"
    checks_output_finite = True  # eq. 5 carries e, ė or r in every term: a non-finite input makes T non-finite

    def __init__(
        self,
        gains: DacGains = TABLE2,
        torque_limits: object = TORQUE_LIMITS,
        anti_windup: bool = True,
    ) -> None:
        """Create the controller with ``gains`` (default: Table 2)."""
        super().__init__(torque_limits)
        self.anti_windup = bool(anti_windup)
        self._cur = _Frame()  # the last committed step
        self._work = _Frame()  # the step being computed (swapped in when it succeeds)
        self.set_gains(gains)
        self.reset()

    def _build(self) -> None:
        """The constant (5, 7) matrices of eq. 22 and the bounds, from ``self.gains`` and the limits."""
        g = self.gains
        self._p2, self._p3 = g.p2, g.p3
        self._init = np.stack([g.f0, g.k1_0, g.k2_0, g.z1_0, g.z2_0])
        self._init_zero = not np.any(self._init)
        self._rate = np.stack([g.delta, g.alpha1, g.alpha2, g.gamma1, g.gamma2])
        self._weight = np.stack([g.rho, g.beta1, g.beta2, g.lambda1, g.lambda2])
        self._lim = self.torque_limits.copy()  # [N·m] (7,)
        self._neg_lim = -self._lim
        self._sigma = np.stack([getattr(g, n) for n in SIGMA_NAMES])  # [1/s] (5, 7)
        self._leaky = g.leaky
        self._decay = np.ones((5, N_JOINTS))  # e^(−σ·dt), for the dt in _decay_dt
        self._decay_dt = -1.0
        self._projected = g.projected
        bound = np.stack([getattr(g, b) for b in BOUND_NAMES])  # (5, 7), inf: no bound
        self._bound_hi, self._bound_lo = bound, -bound
        with np.errstate(divide="ignore", invalid="ignore"):
            pos = self._rate > 0
            self._int_hi = np.where(pos, (bound - self._init) / np.where(pos, self._rate, 1.0), np.inf)
            self._int_lo = np.where(pos, (-bound - self._init) / np.where(pos, self._rate, 1.0), -np.inf)
        self._int_hi = np.where(np.isnan(self._int_hi), np.inf, self._int_hi)
        self._int_lo = np.where(np.isnan(self._int_lo), -np.inf, self._int_lo)

    def reset(self) -> None:
        """Zero the integrals, forget the previous sample, restore initial values."""
        for fr in (self._cur, self._work):
            fr.mult[1:] = 0.0
            for arr in (fr.r, fr.s, fr.integral, fr.prod, fr.tau, fr.abs_tau, fr.tmp):
                arr.fill(0.0)
            fr.sig[:] = self._init
        self._has_prev = False  # no previous sample: the next step is t = 0
        self.saturated = np.zeros(N_JOINTS, dtype=bool)

    def _limits_changed(self) -> None:
        self._build()

    def set_gains(self, gains: DacGains) -> None:
        """Replace the gains (and rebuild the constant matrices), keeping the integrals (safe at run time)."""
        if not isinstance(gains, DacGains):
            raise ConfigError(f"gains: expected DacGains, got {type(gains).__name__}")
        self.gains = gains
        self._build()

    # ----- the last step's values (copies) -----
    f = property(lambda self: self._cur.sig[0].copy(), doc="[N·m] (7,) auxiliary signal f (eq. 22)")
    k1 = property(lambda self: self._cur.sig[1].copy(), doc="[N·m/rad] (7,) adaptive gain k1 (eq. 22)")
    k2 = property(lambda self: self._cur.sig[2].copy(), doc="[N·m·s/rad] (7,) adaptive gain k2 (eq. 22)")
    z1 = property(lambda self: self._cur.sig[3].copy(), doc="[N·m·s/rad] (7,) feed-forward gain z1 (eq. 22)")
    z2 = property(lambda self: self._cur.sig[4].copy(), doc="[N·m·s²/rad] (7,) feed-forward gain z2 (eq. 22)")
    e = property(lambda self: self._cur.mult[1].copy(), doc="[rad] (7,) e = q_r − q")
    ed = property(lambda self: self._cur.mult[2].copy(), doc="[rad/s] (7,) ė = q̇_r − q̇")
    r = property(lambda self: self._cur.r.copy(), doc="[rad/s] (7,) r = p2·e + p3·ė")
    tau_unsat = property(lambda self: self._cur.tau.copy(), doc="[N·m] (7,) T of eq. 5 before the clamp")
    integrals = property(lambda self: self._cur.integral.copy(),
                         doc="(5, 7) trapezoid integrals of [r, r·e, r·ė, r·q̇_r, r·q̈_r]")

    def law(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        q_r: np.ndarray,
        qd_r: np.ndarray,
        qdd_r: np.ndarray,
        dt: float,
    ) -> np.ndarray:
        """Eq. 22 updates then eq. 5 on validated inputs ((7,) float64 arrays, dt a float > 0); τ [N·m] (7,) clamped.

        Nothing about the inputs is checked here; the output is: a non-finite input or an overflow makes
        T non-finite (every term of eq. 5 carries e, ė or r), which raises NonFiniteError and keeps the
        state. The returned array is new; the controller keeps no reference to the inputs.
        """
        c, w = self._cur, self._work
        mult, r, s, cand, tmp = w.mult, w.r, w.s, w.integral, w.tmp
        sub, mul, add = np.subtract, np.multiply, np.add
        sub(q_r, q, mult[1])  # e [rad]
        sub(qd_r, qd, mult[2])  # ė [rad/s]
        mult[3] = qd_r
        mult[4] = qdd_r
        add(mul(self._p2, mult[1], r), mul(self._p3, mult[2], tmp[0]), r)  # r = p2·e + p3·ė
        mul(mult, r, s)  # integrands [r, r·e, r·ė, r·q̇_r, r·q̈_r]
        if self._has_prev:  # trapezoid: I + dt·(s + s_prev)/2
            add(s, c.s, cand)
            mul(cand, 0.5 * dt, cand)
            if self._leaky:
                if dt != self._decay_dt:
                    self._decay = np.exp(-self._sigma * dt)
                    self._decay_dt = dt
                add(mul(c.integral, self._decay, tmp), cand, cand)
            else:
                add(c.integral, cand, cand)
            if self._projected:
                np.clip(cand, self._int_lo, self._int_hi, cand)
        else:
            cand[:] = c.integral
        mx = self._eq5(w)
        if mx > 0.0 and self.anti_windup:  # some joint saturates (or T is ±inf): freeze its integrals
            over = w.abs_tau > 0.0
            np.copyto(cand, c.integral, where=over)
            mx = self._eq5(w)
        if not math.isfinite(mx) or (self._projected and not math.isfinite(float(np.add.reduce(s, None)))):
            raise NonFiniteError(
                "DAC: the step would make the adaptive signals non-finite (input far out of range); state kept"
            )
        tau = w.tau
        if mx > 0.0:
            tau_cmd = np.minimum(tau, self._lim)
            np.maximum(tau_cmd, self._neg_lim, out=tau_cmd)
            self.saturated = w.abs_tau > 0.0
        else:
            tau_cmd = tau.copy()
            self.saturated = np.zeros(N_JOINTS, dtype=bool)
        self._cur, self._work = w, c
        self._has_prev = True
        return tau_cmd

    def _eq5(self, w: _Frame) -> float:
        """Signals (eq. 22) and T (eq. 5) into ``w`` from its integral; returns max(|T| − limit)."""
        sig, tmp = w.sig, w.tmp
        np.multiply(self._rate, w.integral, sig)
        if not self._init_zero:
            np.add(self._init, sig, sig)
        np.add(sig, np.multiply(self._weight, w.s, tmp), sig)
        if self._projected:
            np.clip(sig, self._bound_lo, self._bound_hi, sig)
        np.add.reduce(np.multiply(sig, w.mult, w.prod), 0, None, w.tau)  # eq. 5
        # max(|T| − limit): > 0 iff a joint saturates (the difference of two floats is > 0 iff a > b); nan or
        # inf iff T is not finite (|T| − limit cannot overflow).
        np.subtract(np.abs(w.tau, w.abs_tau), self._lim, w.abs_tau)
        return float(np.maximum.reduce(w.abs_tau))

    def signals(self) -> dict[str, np.ndarray]:
        """Last f, k1, k2, z1, z2 (eq. 22), r, e [rad] and ė [rad/s], each (7,) (copies)."""
        return {k: v.copy() for k, v in self._cur.views.items()}

    def signal_views(self) -> dict[str, np.ndarray]:
        """The same as :meth:`signals` without copies: read-only views, valid until the next step."""
        return self._cur.views
