"""Tests of the decentralized adaptive controller (eq. 5 and 22)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_dac.controllers import DacGains, DecentralizedAdaptiveController, PidController, PidGains
from baxter_dac.controllers.dac import BOUND_NAMES, BOUND_OFF, GAIN_NAMES, SIGMA_NAMES, TABLE2
from baxter_dac.params import read_param_file
from baxter_model.errors import BaxterDacError, ConfigError, NonFiniteError, ShapeError
from baxter_model.paths import config_dir

RNG = np.random.default_rng(7)


def _rand_inputs(scale: float = 0.05) -> tuple[np.ndarray, ...]:
    return tuple(RNG.normal(0.0, scale, 7) for _ in range(5))


def test_single_step_matches_hand_computation() -> None:
    """Two steps computed by hand from eq. 22 (trapezoid) and eq. 5 match to 1e-12."""
    g = TABLE2
    c = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    dt = 0.01
    x0 = _rand_inputs()
    x1 = _rand_inputs()
    c.step(*x0, dt)
    tau = c.step(*x1, dt)

    def parts(q, qd, q_r, qd_r, qdd_r):  # noqa: ANN001, ANN202
        e, ed = q_r - q, qd_r - qd
        r = g.p2 * e + g.p3 * ed
        return e, ed, r, [r, r * e, r * ed, r * qd_r, r * qdd_r]

    _, _, _, s0 = parts(*x0)
    e, ed, r, s1 = parts(*x1)
    integ = [0.5 * dt * (a + b) for a, b in zip(s0, s1, strict=True)]
    f = g.delta * integ[0] + g.rho * r
    k1 = g.alpha1 * integ[1] + g.beta1 * r * e
    k2 = g.alpha2 * integ[2] + g.beta2 * r * ed
    z1 = g.gamma1 * integ[3] + g.lambda1 * r * x1[3]
    z2 = g.gamma2 * integ[4] + g.lambda2 * r * x1[4]
    expected = f + k1 * e + k2 * ed + z1 * x1[3] + z2 * x1[4]
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.signals()["k1"], k1, rtol=0, atol=1e-12)


def test_first_step_has_zero_integrals() -> None:
    """At t = 0 all integrals are 0, so f = f(0) + ρ·r and k1 = k1(0) + β1·r·e."""
    g = dataclasses.replace(TABLE2, f0=np.full(7, 0.5), k1_0=np.full(7, 2.0))
    c = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    q, qd, q_r, qd_r, qdd_r = _rand_inputs()
    c.step(q, qd, q_r, qd_r, qdd_r, 0.01)
    e, ed = q_r - q, qd_r - qd
    r = g.p2 * e + g.p3 * ed
    np.testing.assert_allclose(c.f, 0.5 + g.rho * r, atol=1e-12)
    np.testing.assert_allclose(c.k1, 2.0 + g.beta1 * r * e, atol=1e-12)


def test_trapezoid_integral_of_known_signal() -> None:
    """The integral of r(t) = sin(t) by the trapezoid rule matches its closed form (1 − cos t) to O(dt²)."""
    g = DacGains(**{n: np.zeros(7) for n in GAIN_NAMES})
    g = dataclasses.replace(g, p2=np.ones(7), delta=np.ones(7))
    c = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    dt = 0.001
    ts = np.arange(0, 2.0 + dt / 2, dt)
    for t in ts:
        c.step(np.zeros(7), np.zeros(7), np.full(7, np.sin(t)), np.zeros(7), np.zeros(7), dt)
    # f = δ ∫ r = 1 - cos(T); trapezoid error ≈ T·dt²/12·max|r''| < 2e-7
    np.testing.assert_allclose(c.f, 1 - np.cos(ts[-1]), atol=2e-7)
    assert abs(c.f[0] - (1 - np.cos(ts[-1]))) > 1e-12  # the rule is not exact: it is the trapezoid


def test_auxiliary_signal_equals_eq23_pid() -> None:
    """With only δ, ρ non-zero, T = f equals the eq. 23 PID (exact for a quadratic error, e(0) = 0)."""
    zeros = {n: np.zeros(7) for n in GAIN_NAMES}
    g = DacGains(**{**zeros, "p2": TABLE2.p2, "p3": TABLE2.p3, "delta": TABLE2.delta, "rho": TABLE2.rho})
    dac = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    pid = PidController(PidGains.from_dac(g), torque_limits=np.full(7, 1e9), anti_windup="none")
    a = RNG.normal(0, 0.5, 7)
    b = RNG.normal(0, 0.5, 7)
    dt = 0.01
    for k in range(300):
        t = k * dt
        e = a * t + b * t**2  # e(0) = 0; ė linear so the trapezoid of ė is exactly e
        ed = a + 2 * b * t
        tau_d = dac.step(np.zeros(7), np.zeros(7), e, ed, np.zeros(7), dt)
        tau_p = pid.step(np.zeros(7), np.zeros(7), e, ed, np.zeros(7), dt)
        np.testing.assert_allclose(tau_d, tau_p, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(dac.f, tau_d, atol=1e-12)


def test_saturation_clamps_and_freezes_integrals() -> None:
    """A saturated joint is clamped to its limit and its integrals do not wind up."""
    c = DecentralizedAdaptiveController(TABLE2)
    big = np.full(7, 1.0)  # 57° error: saturates every joint
    for _ in range(50):
        tau = c.step(np.zeros(7), np.zeros(7), big, np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_allclose(np.abs(tau), c.torque_limits)
    assert c.saturated.all()
    np.testing.assert_allclose(c.integrals, 0.0)  # frozen from the first (saturated) step on
    free = DecentralizedAdaptiveController(TABLE2, anti_windup=False)
    for _ in range(50):
        free.step(np.zeros(7), np.zeros(7), big, np.zeros(7), np.zeros(7), 0.01)
    assert np.all(free.integrals[0] > 0.4)


def test_reset_restores_initial_state() -> None:
    """reset() makes the next run identical to the first."""
    c = DecentralizedAdaptiveController()
    xs = [_rand_inputs() for _ in range(20)]
    first = [c.step(*x, 0.01) for x in xs]
    c.reset()
    second = [c.step(*x, 0.01) for x in xs]
    np.testing.assert_array_equal(np.array(first), np.array(second))


@pytest.mark.parametrize("field", ["q", "qd", "q_r", "qd_r", "qdd_r"])
def test_wrong_shape_raises_typed_error(field: str) -> None:
    """A (6,) input raises ShapeError naming the field."""
    args = dict(zip(["q", "qd", "q_r", "qd_r", "qdd_r"], _rand_inputs(), strict=True))
    args[field] = np.zeros(6)
    with pytest.raises(ShapeError, match=field):
        DecentralizedAdaptiveController().step(**args, dt=0.01)


def test_nan_raises_typed_error_and_keeps_state() -> None:
    """NaN input raises NonFiniteError and leaves the controller's state unchanged."""
    c = DecentralizedAdaptiveController()
    c.step(*_rand_inputs(), 0.01)
    before = c.integrals
    q = np.zeros(7)
    q[3] = np.nan
    with pytest.raises(NonFiniteError, match="q: non-finite"):
        c.step(q, *_rand_inputs()[:4], 0.01)
    np.testing.assert_array_equal(c.integrals, before)
    with pytest.raises(BaxterDacError):
        c.step(*_rand_inputs(), float("nan"))


def test_invalid_gains_raise_config_error() -> None:
    """Negative rates, wrong lengths and unknown names are rejected with the field named."""
    with pytest.raises(ConfigError, match="delta"):
        dataclasses.replace(TABLE2, delta=-np.ones(7))
    with pytest.raises(ShapeError, match="alpha1"):
        dataclasses.replace(TABLE2, alpha1=np.ones(6))
    with pytest.raises(ConfigError, match="unknown"):
        DacGains.from_mapping({**{n: np.ones(7) for n in GAIN_NAMES}, "gama1": np.ones(7)})


def test_table2_file_holds_the_paper_table() -> None:
    """config/dac_table2.yaml holds Table 2 exactly (and the parameter defaults agree)."""
    values = read_param_file(config_dir() / "dac_table2.yaml")
    paper = {
        "delta": [30, 60, 40, 30, 7, 40, 2], "rho": [30, 60, 40, 30, 7, 6, 2],
        "alpha1": [6000, 6000, 6000, 6000, 10200, 102000, 1200], "beta1": [600, 600, 600, 600, 1020, 10200, 120],
        "p2": [1] * 7, "p3": [0.3] * 7, "alpha2": [6] * 7, "beta2": [0.6] * 7,
        "gamma1": [60] * 7, "lambda1": [6] * 7, "gamma2": [60] * 7, "lambda2": [6] * 7,
    }
    for name, row in paper.items():
        assert values[f"dac.{name}"] == pytest.approx(row), name
        np.testing.assert_allclose(getattr(TABLE2, name), row)


def test_absurd_finite_input_does_not_poison_the_state() -> None:
    """An input that would overflow the adaptive signals raises NonFiniteError and leaves the state usable."""
    c = DecentralizedAdaptiveController()
    c.step(*_rand_inputs(), 0.01)
    before = c.integrals
    q = np.zeros(7)
    q[1] = 1e160
    with pytest.raises(NonFiniteError, match="non-finite"):
        c.step(q, np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_array_equal(c.integrals, before)
    assert np.all(np.isfinite(c.step(*_rand_inputs(), 0.01)))


class _ReferenceDac:
    """Today's (before the fast path) implementation of eq. 22 + eq. 5, kept verbatim as the reference."""

    def __init__(self, g: DacGains, limits: np.ndarray, anti_windup: bool) -> None:
        self.g, self.lim, self.anti_windup = g, limits, anti_windup
        self.integral = np.zeros((5, 7))
        self.prev = None

    def _signals_from(self, integral: np.ndarray, s: np.ndarray) -> np.ndarray:
        g = self.g
        init = np.stack([g.f0, g.k1_0, g.k2_0, g.z1_0, g.z2_0])
        rate = np.stack([g.delta, g.alpha1, g.alpha2, g.gamma1, g.gamma2])
        weight = np.stack([g.rho, g.beta1, g.beta2, g.lambda1, g.lambda2])
        return init + rate * integral + weight * s

    def step(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN201
        g = self.g
        e = q_r - q
        ed = qd_r - qd
        r = g.p2 * e + g.p3 * ed
        s = np.stack([r, r * e, r * ed, r * qd_r, r * qdd_r])
        candidate = self.integral.copy() if self.prev is None else self.integral + 0.5 * dt * (s + self.prev)
        sig = self._signals_from(candidate, s)
        multipliers = np.stack([np.ones(7), e, ed, qd_r, qdd_r])
        tau = np.sum(sig * multipliers, axis=0)
        over = np.abs(tau) > self.lim
        if self.anti_windup and np.any(over):
            candidate[:, over] = self.integral[:, over]
            sig = self._signals_from(candidate, s)
            tau = np.sum(sig * multipliers, axis=0)
        self.integral, self.prev = candidate, s
        tau_cmd = np.clip(tau, -self.lim, self.lim)
        sigs = dict(zip(("f", "k1", "k2", "z1", "z2"), sig, strict=True)) | {"r": r, "e": e, "ed": ed}
        return tau_cmd, tau_cmd != tau, sigs, tau


@pytest.mark.parametrize("anti_windup", [True, False])
@pytest.mark.parametrize("dt", [0.01, 0.001])
def test_fast_step_equals_the_reference_implementation(anti_windup: bool, dt: float) -> None:
    """On random inputs with saturation and anti-windup, step and law equal the reference to 1e-13."""
    rng = np.random.default_rng(11)
    scale = rng.uniform(0.5, 2.0, 7)
    init = {n: rng.normal(0.0, 0.5, 7) for n in ("f0", "k1_0", "k2_0", "z1_0", "z2_0")}
    gains = dataclasses.replace(TABLE2.scaled(1.3), p3=TABLE2.p3 * scale, **init)
    limits = np.array([50.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])
    ref = _ReferenceDac(gains, limits, anti_windup)
    checked = DecentralizedAdaptiveController(gains, limits, anti_windup=anti_windup)
    fast = DecentralizedAdaptiveController(gains, limits, anti_windup=anti_windup)
    n_sat = 0
    for k in range(400):
        amp = 0.6 if (k // 50) % 2 else 0.02  # alternate calm stretches and saturating ones
        x = [rng.normal(0.0, amp, 7) for _ in range(5)]
        tau_ref, sat_ref, sig_ref, unsat_ref = ref.step(*x, dt)
        tau_c = checked.step(*x, dt)
        tau_f = fast.law(*x, dt)
        n_sat += int(sat_ref.sum())
        for tau in (tau_c, tau_f):
            np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=1e-13)
        for c in (checked, fast):
            np.testing.assert_array_equal(c.saturated, sat_ref)
            np.testing.assert_allclose(c.tau_unsat, unsat_ref, rtol=1e-15, atol=1e-13)
            for name, val in c.signals().items():
                np.testing.assert_allclose(val, sig_ref[name], rtol=1e-15, atol=1e-13, err_msg=name)
            np.testing.assert_allclose(c.integrals, ref.integral, rtol=1e-15, atol=1e-13)
    assert n_sat > 50  # the saturation / anti-windup branch was exercised


def test_robustness_off_is_the_papers_law() -> None:
    """σ = 0 and every bound at BOUND_OFF (as the parameter defaults) give exactly the paper's law."""
    off = dataclasses.replace(TABLE2, **{n: np.zeros(7) for n in SIGMA_NAMES},
                              **{b: np.full(7, BOUND_OFF) for b in BOUND_NAMES})
    assert not off.leaky and not off.projected
    a, b = DecentralizedAdaptiveController(TABLE2), DecentralizedAdaptiveController(off)
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = [rng.normal(0.0, 0.3, 7) for _ in range(5)]
        np.testing.assert_array_equal(a.step(*x, 0.01), b.step(*x, 0.01))


def test_leakage_settles_at_the_discrete_fixed_point() -> None:
    """With σ > 0 a constant r makes f settle at δ·dt·r/(1 − e^(−σ·dt)) instead of growing without bound."""
    zeros = {n: np.zeros(7) for n in GAIN_NAMES}
    sigma = np.linspace(0.5, 3.0, 7)
    g = DacGains(**{**zeros, "p2": np.ones(7), "delta": np.full(7, 10.0), "sigma_f": sigma})
    leaky = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    plain = DecentralizedAdaptiveController(dataclasses.replace(g, sigma_f=np.zeros(7)),
                                            torque_limits=np.full(7, 1e9))
    dt, e = 0.01, np.full(7, 0.1)
    for _ in range(6000):  # 60 s: e^(−σ·60) < 1e-13 for σ >= 0.5
        leaky.step(np.zeros(7), np.zeros(7), e, np.zeros(7), np.zeros(7), dt)
        plain.step(np.zeros(7), np.zeros(7), e, np.zeros(7), np.zeros(7), dt)
    expected = 10.0 * dt * 0.1 / (1.0 - np.exp(-sigma * dt))
    np.testing.assert_allclose(leaky.f, expected, rtol=1e-9)
    np.testing.assert_allclose(plain.f, 10.0 * 0.1 * 5999 * dt, rtol=1e-9)  # the plain law: δ·r·t


def test_projection_keeps_every_signal_and_its_state_within_bounds() -> None:
    """Under a persistent error f … z2 stay within their bounds, and the adapted part stops at the bound."""
    bounds = {"f_max": 0.5, "k1_max": 20.0, "k2_max": 0.5, "z1_max": 1.5, "z2_max": 0.5}
    g = dataclasses.replace(TABLE2, k1_0=np.full(7, 5.0), **{k: np.full(7, v) for k, v in bounds.items()})
    c = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    free = DecentralizedAdaptiveController(dataclasses.replace(g, **{b: np.full(7, np.inf) for b in BOUND_NAMES}),
                                           torque_limits=np.full(7, 1e9))
    e, ed, qd_r, qdd_r = np.full(7, 0.05), np.full(7, 0.02), np.full(7, 0.3), np.full(7, 0.4)
    for _ in range(300):
        for ctrl in (c, free):
            ctrl.step(np.zeros(7), -ed, e, qd_r, qdd_r, 0.01)
        for name, bound in bounds.items():
            assert np.all(np.abs(c.signals()[name[:-4]]) <= bound + 1e-12), name
    for name, bound in bounds.items():
        assert np.all(np.abs(free.signals()[name[:-4]]) > bound), name  # the bounds were active
    c.step(np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), 0.01)  # error gone: adapted part only
    np.testing.assert_allclose(c.k1, 20.0, rtol=1e-12)  # projected state: at the bound, not wound up past it
    np.testing.assert_allclose(c.f, 0.5, rtol=1e-12)


def test_invalid_robustness_options_raise() -> None:
    """Negative σ, non-positive bounds, bounds below |initial value| and wrong lengths are rejected, named."""
    with pytest.raises(ConfigError, match="sigma_k2"):
        dataclasses.replace(TABLE2, sigma_k2=np.full(7, -0.1))
    with pytest.raises(ConfigError, match="k1_max"):
        dataclasses.replace(TABLE2, k1_max=np.zeros(7))
    with pytest.raises(ConfigError, match="k2_max"):
        dataclasses.replace(TABLE2, k2_0=np.full(7, 3.0), k2_max=np.full(7, 2.0))
    with pytest.raises(ShapeError, match="z1_max"):
        dataclasses.replace(TABLE2, z1_max=np.ones(6))
    g = DacGains.from_mapping({**{n: getattr(TABLE2, n) for n in GAIN_NAMES}, "sigma_k1": np.full(7, 0.2)})
    assert g.leaky and not g.projected


def test_set_gains_rebuilds_the_constant_matrices() -> None:
    """After set_gains the step uses the new gains (matrices rebuilt) and keeps the integrals, as the reference."""
    rng = np.random.default_rng(2)
    limits = np.array([50.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])
    new = dataclasses.replace(TABLE2.scaled(0.5), p2=np.full(7, 2.0), k1_0=np.full(7, 1.0))
    ref, c = _ReferenceDac(TABLE2, limits, True), DecentralizedAdaptiveController(TABLE2, limits)
    for k in range(60):
        if k == 30:
            ref.g = new
            c.set_gains(new)
        x = [rng.normal(0.0, 0.1, 7) for _ in range(5)]
        np.testing.assert_allclose(c.step(*x, 0.01), ref.step(*x, 0.01)[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(c.integrals, ref.integral, rtol=1e-15, atol=1e-13)


def test_signal_views_are_read_only_and_current() -> None:
    """signal_views() equal signals() after each step and cannot be written through."""
    c = DecentralizedAdaptiveController()
    for _ in range(3):
        c.step(*_rand_inputs(), 0.01)
        views, copies = c.signal_views(), c.signals()
        assert views.keys() == copies.keys()
        for name in views:
            np.testing.assert_array_equal(views[name], copies[name])
    with pytest.raises(ValueError):
        views["k1"][0] = 1.0


def test_lowered_torque_limits_clamp_the_next_step() -> None:
    """set_torque_limits at run time: the next command is within the new limits (the cached clamp follows)."""
    from baxter_dac.controllers.dac import TABLE2, DecentralizedAdaptiveController

    ctrl = DecentralizedAdaptiveController(TABLE2)
    big = np.full(7, 1.0)
    ctrl.step(np.zeros(7), np.zeros(7), big, np.zeros(7), np.zeros(7), 0.01)
    low = np.full(7, 0.5)
    ctrl.set_torque_limits(low)
    tau = ctrl.step(np.zeros(7), np.zeros(7), big, big, np.zeros(7), 0.01)
    assert np.all(np.abs(tau) <= low + 1e-12) and ctrl.saturated.any()


def test_dac_gains_missing_from_a_mapping_are_named() -> None:
    """DacGains.from_mapping names every missing Table 2 gain."""
    from baxter_dac.controllers.dac import GAIN_NAMES, DacGains

    values = {n: getattr(TABLE2, n) for n in GAIN_NAMES if n not in ("p2", "lambda2")}
    with pytest.raises(ConfigError, match=r"^DAC gains: missing \['p2', 'lambda2'\]$"):
        DacGains.from_mapping(values)


# ----- the bounds and anti-windup on both sides, eq. 23 off p2 = 1, the state after reset (issue 21) -----
BOUNDS = {"f_max": 0.5, "k1_max": 20.0, "k2_max": 0.1, "z1_max": 1.5, "z2_max": 0.5}


@pytest.mark.parametrize(("inputs", "back"), [
    ((0.05, -0.5, 0.3, 0.4), (0.05, -0.01, 0.3, 0.4)),  # r < 0: k1, z1, z2 down, k2 up; then r > 0, same signs
    ((0.5, -0.1, -0.3, -0.4), (0.01, -0.05, -0.3, -0.4)),  # r > 0: k2, z1, z2 down, k1 up; then r < 0
    ((-0.05, -0.02, 0.3, -0.4), None),  # r < 0, r·e > 0, r·ė > 0: z1 down, k1, k2, z2 up
])
def test_each_signal_is_held_at_either_bound_and_its_state_stops_there(inputs: tuple, back: tuple | None) -> None:
    """Each signal stays within ±its bound and, where it reached one, its adapted part stays exactly there: no windup."""
    e, ed, qd_r, qdd_r = (np.full(7, x) for x in inputs)
    g = dataclasses.replace(TABLE2, f0=np.full(7, 0.1), k1_0=np.full(7, 5.0), z1_0=np.full(7, -0.2),
                            delta=np.full(7, 0.5), alpha2=np.full(7, 0.9),
                            **{k: np.full(7, v) for k, v in BOUNDS.items()})
    c = DecentralizedAdaptiveController(g, torque_limits=np.full(7, 1e9))
    for _ in range(400):
        c.step(np.zeros(7), qd_r - ed, e, qd_r, qdd_r, 0.01)  # e = q_r − q, ė = q̇_r − q̇
        for name, bound in BOUNDS.items():
            assert np.all(np.abs(c.signals()[name[:-4]]) <= bound), name
    sides = {n[:-4]: np.sign(c.signals()[n[:-4]]) * (np.abs(c.signals()[n[:-4]]) == b) for n, b in BOUNDS.items()}
    assert sum(int(np.count_nonzero(v)) for k, v in sides.items() if k != "f") >= 14, sides
    assert {-1.0, 1.0} <= set(np.concatenate(list(sides.values())).tolist()), sides  # both bounds were reached
    c.step(np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), 0.01)  # error gone: the adapted part
    for name, bound in BOUNDS.items():
        sig, side = name[:-4], sides[name[:-4]]
        if sig != "f":  # f's adapted part is δ·∫r with δ = 0.5: far from its bound; its clamp is checked above
            np.testing.assert_allclose(c.signals()[sig][side != 0], (side * bound)[side != 0], rtol=1e-12,
                                       err_msg=sig)
    if back is None:
        return
    e, ed, qd_r, qdd_r = (np.full(7, x) for x in back)  # the same signs, r reversed: every integrand reverses
    c.step(np.zeros(7), qd_r - ed, e, qd_r, qdd_r, 0.01)
    for name, bound in BOUNDS.items():
        sig, side = name[:-4], sides[name[:-4]]
        if sig != "f":  # a state stopped at its bound leaves it at once; a wound-up one would stay there
            assert np.all((side * c.signals()[sig])[side != 0] < bound), (sig, c.signals()[sig])


def test_an_initial_value_exactly_at_its_bound_is_accepted_and_beyond_refused_in_full() -> None:
    """|k1_0| equal to k1_max is taken; 1 % beyond is refused naming the bound and the initial value."""
    dataclasses.replace(TABLE2, k1_0=np.full(7, 20.0), k1_max=np.full(7, 20.0))
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(TABLE2, k1_0=np.full(7, -20.2), k1_max=np.full(7, 20.0))
    assert str(err.value) == f"k1_max: expected bounds >= |k1_0|, got {[20.0] * 7} for {[-20.2] * 7}"


def test_eq23_with_p2_other_than_one() -> None:
    """Eq. 23 off Table 2's p2 = 1: KP = δ·p3 + ρ·p2, KI = δ·p2, KD = ρ·p3 with p2 = 2, p3 = 0.5, δ = 3, ρ = 5."""
    g = dataclasses.replace(TABLE2, p2=np.full(7, 2.0), p3=np.full(7, 0.5), delta=np.full(7, 3.0), rho=np.full(7, 5.0))
    kp, ki, kd = g.equivalent_pid()
    np.testing.assert_array_equal(kp, np.full(7, 11.5))
    np.testing.assert_array_equal(ki, np.full(7, 6.0))
    np.testing.assert_array_equal(kd, np.full(7, 2.5))


def test_reset_restores_the_initial_signals_and_an_unsaturated_bool_mask_and_set_gains_checks_its_type() -> None:
    """A reset restores f … z2, e, ė and a bool mask, and steps as a new controller; set_gains refuses a dict by type."""
    g = dataclasses.replace(TABLE2, f0=np.full(7, 0.3), k2_0=np.full(7, 0.2))
    c = DecentralizedAdaptiveController(g)
    xs = [_rand_inputs() for _ in range(5)]
    for x in xs:
        c.step(*x, 0.01)
    c.reset()
    np.testing.assert_array_equal(c.f, 0.3)
    np.testing.assert_array_equal(c.k2, 0.2)
    np.testing.assert_array_equal(c.e, 0.0)
    np.testing.assert_array_equal(c.ed, 0.0)
    assert c.saturated.dtype == bool and not c.saturated.any()
    fresh = DecentralizedAdaptiveController(g)
    np.testing.assert_array_equal(c.step(*xs[0], 0.01), fresh.step(*xs[0], 0.01))
    np.testing.assert_array_equal(c.step(*xs[1], 0.01), fresh.step(*xs[1], 0.01))
    assert c.saturated.dtype == bool
    with pytest.raises(ConfigError) as err:
        c.set_gains({})
    assert str(err.value) == "gains: expected DacGains, got dict"
