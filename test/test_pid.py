"""Tests of the decentralized PID (ros2_control effort-mode form, eq. 23 gains)."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_dac.controllers import PidController, PidGains
from baxter_dac.controllers.dac import TABLE2
from baxter_model.errors import ConfigError, ShapeError


def test_eq23_gains() -> None:
    """from_dac gives KP = δp3 + ρp2, KI = δp2, KD = ρp3 for Table 2."""
    g = PidGains.from_dac(TABLE2)
    np.testing.assert_allclose(g.kp, [39, 78, 52, 39, 9.1, 18, 2.6])
    np.testing.assert_allclose(g.ki, [30, 60, 40, 30, 7, 40, 2])
    np.testing.assert_allclose(g.kd, [9, 18, 12, 9, 2.1, 1.8, 0.6])


def test_single_step_closed_form() -> None:
    """Second step: u = k_ff·q̇_r + kp·e + ki·dt(e0+e1)/2 + kd·ė."""
    g = PidGains(kp=np.full(7, 3.0), ki=np.full(7, 2.0), kd=np.full(7, 0.5), k_ff=np.full(7, 0.1))
    c = PidController(g, anti_windup="none")
    e0, e1 = np.full(7, 0.1), np.full(7, 0.2)
    c.step(np.zeros(7), np.zeros(7), e0, np.zeros(7), np.zeros(7), 0.01)
    u = c.step(np.zeros(7), np.full(7, -0.3), e1, np.full(7, 0.4), np.zeros(7), 0.01)
    expected = 0.1 * 0.4 + 3.0 * 0.2 + 2.0 * 0.01 * 0.15 + 0.5 * (0.4 + 0.3)
    np.testing.assert_allclose(u, expected, atol=1e-12)


def test_integral_clamp() -> None:
    """|ki·∫e| never exceeds i_clamp."""
    g = PidGains(kp=np.zeros(7), ki=np.full(7, 10.0), kd=np.zeros(7), i_clamp=np.full(7, 0.5))
    c = PidController(g, anti_windup="none")
    for _ in range(100):
        u = c.step(np.zeros(7), np.zeros(7), np.full(7, 1.0), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_allclose(u, 0.5)


def test_output_clamp_and_anti_windup() -> None:
    """The output is clamped to the torque limits and the integral stops while saturated."""
    g = PidGains(kp=np.full(7, 100.0), ki=np.full(7, 10.0), kd=np.zeros(7))
    c = PidController(g)
    for _ in range(100):
        u = c.step(np.zeros(7), np.zeros(7), np.full(7, 1.0), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_allclose(np.abs(u), c.torque_limits)
    assert np.all(c.i_term == 0.0)


def test_invalid_gains() -> None:
    """Negative gains and unknown anti-windup modes raise ConfigError."""
    with pytest.raises(ConfigError, match="kp"):
        PidGains(kp=-np.ones(7), ki=np.zeros(7), kd=np.zeros(7))
    with pytest.raises(ConfigError, match="anti_windup"):
        PidController(PidGains.from_dac(TABLE2), anti_windup="clamp")


def test_lowered_torque_limits_clamp_both_signs() -> None:
    """set_torque_limits at run time: a large negative error is clamped at the new −limit, not the old one."""
    from baxter_dac.controllers.pid import PidController, PidGains

    ctrl = PidController(PidGains(kp=np.full(7, 100.0), ki=np.zeros(7), kd=np.zeros(7)))
    low = np.full(7, 0.5)
    ctrl.set_torque_limits(low)
    tau = ctrl.step(np.zeros(7), np.zeros(7), np.full(7, -1.0), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_allclose(tau, -low)


def test_from_dac_keeps_the_feed_forward_and_names_it_in_errors() -> None:
    """from_dac passes k_ff through (scalar or per joint) and a k_ff of the wrong length is refused by name."""
    assert np.all(PidGains.from_dac(TABLE2, k_ff=0.5).k_ff == 0.5)
    np.testing.assert_array_equal(PidGains.from_dac(TABLE2, k_ff=list(range(7))).k_ff, np.arange(7.0))
    assert np.all(PidGains.from_dac(TABLE2).k_ff == 0.0)
    with pytest.raises(ShapeError, match=r"^k_ff: expected 7 values \(one per joint\) or a scalar, got 3$"):
        PidGains.from_dac(TABLE2, k_ff=[1, 2, 3])


def test_signals_before_and_after_a_step() -> None:
    """signals(): e, ed, i_term, each a (7,) copy, zero after reset and the last step's values after one."""
    c = PidController(PidGains(kp=np.ones(7), ki=np.full(7, 2.0), kd=np.ones(7)), anti_windup="none")
    s = c.signals()
    assert set(s) == {"e", "ed", "i_term"} and all(v.shape == (7,) and not v.any() for v in s.values())
    c.step(np.zeros(7), np.zeros(7), np.full(7, 0.1), np.full(7, 0.2), np.zeros(7), 0.01)
    c.step(np.zeros(7), np.zeros(7), np.full(7, 0.3), np.full(7, 0.4), np.zeros(7), 0.01)
    s = c.signals()
    np.testing.assert_allclose(s["e"], 0.3)
    np.testing.assert_allclose(s["ed"], 0.4)
    np.testing.assert_allclose(s["i_term"], 2.0 * 0.01 * (0.1 + 0.3) / 2)
    s["e"][:] = 9.0
    np.testing.assert_allclose(c.signals()["e"], 0.3)  # a copy
    c.reset()
    assert not any(v.any() for v in c.signals().values())


def test_an_output_exactly_at_the_limit_is_not_saturated_and_keeps_integrating() -> None:
    """|u| == limit is not beyond it: not flagged saturated, the integral advances; just above it is frozen."""
    lim = np.full(7, 2.0)
    g = PidGains(kp=np.full(7, 10.0), ki=np.full(7, 1e-9), kd=np.zeros(7))
    at = PidController(g, torque_limits=lim)
    e = np.full(7, 0.2)  # kp·e = 2.0 exactly (ki·∫e = 0 on the first step)
    tau = at.step(np.zeros(7), np.zeros(7), e, np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_array_equal(tau, lim)
    assert not at.saturated.any()
    over = PidController(g, torque_limits=lim)
    over.step(np.zeros(7), np.zeros(7), np.nextafter(e, 1.0), np.zeros(7), np.zeros(7), 0.01)
    assert over.saturated.all()


def test_conditional_integration_freezes_only_the_saturated_joints() -> None:
    """One joint beyond its limit: its integral is frozen and it is flagged; the others keep kp·e + ki·∫e exactly."""
    g = PidGains(kp=np.full(7, 1.0), ki=np.full(7, 100.0), kd=np.zeros(7))
    c = PidController(g, torque_limits=np.full(7, 5.0))
    e = np.full(7, 0.1)
    e[2] = 10.0  # kp·e alone is 10 N·m > 5
    dt = 0.01
    for _ in range(3):
        tau = c.step(np.zeros(7), np.zeros(7), e, np.zeros(7), np.zeros(7), dt)
    free = np.arange(7) != 2
    integral = 2 * dt * 0.1  # two trapezoids of a constant error
    np.testing.assert_allclose(tau[free], 1.0 * 0.1 + 100.0 * integral, rtol=1e-12)
    assert tau[2] == 5.0
    np.testing.assert_array_equal(c.saturated, ~free)
    assert c.i_term[2] == 0.0  # frozen at its start


def test_a_wrong_gains_object_is_refused_by_type_name() -> None:
    """set_gains and the constructor name the type they got instead of PidGains."""
    c = PidController(PidGains.from_dac(TABLE2))
    with pytest.raises(ConfigError, match=r"^gains: expected PidGains, got dict$"):
        c.set_gains({"kp": 1.0})
    with pytest.raises(ConfigError, match=r"^gains: expected PidGains, got DacGains$"):
        PidController(TABLE2)


def test_from_dac_passes_the_integral_clamp_through() -> None:
    """from_dac(i_clamp=…) is the clamp of the gains it returns (scalar or per joint); default: no clamp."""
    assert np.all(PidGains.from_dac(TABLE2, i_clamp=3.0).i_clamp == 3.0)
    assert np.all(np.isinf(PidGains.from_dac(TABLE2).i_clamp))


@pytest.mark.parametrize("ki", [0.5, 1.0, 1.5])
def test_the_integral_clamp_holds_for_small_integral_gains_too(ki: float) -> None:
    """|ki·∫e| stops at i_clamp for ki ≤ 1 as for ki > 1 (the bound on ∫e is i_clamp/ki for every ki > 0)."""
    g = PidGains(kp=np.zeros(7), ki=np.full(7, ki), kd=np.zeros(7), i_clamp=np.full(7, 0.2))
    c = PidController(g, anti_windup="none")
    for _ in range(200):
        u = c.step(np.zeros(7), np.zeros(7), np.full(7, 1.0), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_allclose(u, 0.2, rtol=1e-12)


def test_reset_leaves_boolean_unsaturated_flags_and_a_zero_integral_term() -> None:
    """After reset: saturated is a (7,) bool array of False, i_term (7,) zeros, whatever the last step was."""
    c = PidController(PidGains(kp=np.full(7, 1e3), ki=np.ones(7), kd=np.zeros(7)))
    c.step(np.zeros(7), np.zeros(7), np.ones(7), np.zeros(7), np.zeros(7), 0.01)
    assert c.saturated.all()
    c.reset()
    assert c.saturated.dtype == bool and c.saturated.shape == (7,) and not c.saturated.any()
    assert c.i_term.shape == (7,) and not c.i_term.any()


def test_the_integral_clamp_edge_zero_is_refused_and_huge_means_none() -> None:
    """i_clamp: 0 or below is refused by name; 1e-12 is a clamp; inf, and anything ≥ 1e300, is no clamp (inf)."""
    z = np.zeros(7)
    for bad in (0.0, -1.0):
        with pytest.raises(ConfigError, match=r"^i_clamp: expected values > 0, got \["):
            PidGains(kp=z, ki=z, kd=z, i_clamp=np.full(7, bad))
    assert np.all(PidGains(kp=z, ki=z, kd=z, i_clamp=np.full(7, 1e-12)).i_clamp == 1e-12)
    for none in (np.inf, 1e300, 1e308):
        assert np.all(np.isinf(PidGains(kp=z, ki=z, kd=z, i_clamp=np.full(7, none)).i_clamp))
    assert np.all(np.isinf(PidGains(kp=z, ki=z, kd=z).i_clamp))
    assert np.all(PidGains(kp=z, ki=z, kd=z, i_clamp=np.full(7, 1e299)).i_clamp == 1e299)


def test_gains_of_the_wrong_length_or_sign_are_refused_by_name() -> None:
    """Each gain of the wrong length or with a negative entry is refused with its own name; 0 is a valid gain."""
    from baxter_model.errors import BaxterDacError

    z = np.zeros(7)
    for name in ("kp", "ki", "kd", "k_ff"):
        with pytest.raises(BaxterDacError, match=rf"^{name}: expected 7 values \(one per joint\) or a scalar, got 6$"):
            PidGains(**{"kp": z, "ki": z, "kd": z, name: np.zeros(6)})
        neg = z.copy()
        neg[5] = -1e-12
        with pytest.raises(ConfigError, match=rf"^{name}: expected values >= 0, got \["):
            PidGains(**{"kp": z, "ki": z, "kd": z, name: neg})
    assert PidController(PidGains(kp=z, ki=z, kd=z), anti_windup="none").anti_windup == "none"
    assert PidController(PidGains(kp=[1] * 7, ki=z, kd=z)).gains.kp.dtype == np.float64


def test_a_large_negative_error_saturates_at_minus_the_limit_before_and_after_new_gains() -> None:
    """U below −limit is clamped to −limit with the constructor's limits and after set_gains (the cached −limit)."""
    g = PidGains(kp=np.full(7, 1e3), ki=np.zeros(7), kd=np.zeros(7))
    c = PidController(g)
    args = (np.zeros(7), np.zeros(7), np.full(7, -1.0), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_array_equal(c.step(*args), -c.torque_limits)
    c.set_gains(PidGains(kp=np.full(7, 2e3), ki=np.zeros(7), kd=np.zeros(7)))
    np.testing.assert_array_equal(c.step(*args), -c.torque_limits)


def test_at_the_limit_exactly_the_integral_advances_and_after_freezing_the_flag_is_clear() -> None:
    """|u| == limit: the integral still advances (seen once ki is raised); frozen back to the limit: not flagged."""
    lim, e, dt = np.full(7, 2.0), np.full(7, 0.2), 0.01  # kp·e = 2.0 exactly
    args = (np.zeros(7), np.zeros(7), e, np.zeros(7), np.zeros(7), dt)
    c = PidController(PidGains(kp=np.full(7, 10.0), ki=np.zeros(7), kd=np.zeros(7)), torque_limits=lim)
    c.step(*args)
    c.step(*args)  # u = 2.0 exactly with a previous sample: ∫e advances by dt·e
    c.set_gains(PidGains(kp=np.zeros(7), ki=np.ones(7), kd=np.zeros(7)))
    c.step(np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7), dt)
    np.testing.assert_allclose(c.i_term, dt * 0.2 + dt * 0.1, rtol=1e-12)  # the step at the limit, then half of e
    d = PidController(PidGains(kp=np.full(7, 10.0), ki=np.ones(7), kd=np.zeros(7)), torque_limits=lim)
    d.step(*args)
    tau = d.step(*args)  # 2.0 + ki·∫e > 2: the integral is frozen, and u is back at 2.0, which is not beyond it
    np.testing.assert_array_equal(tau, lim)
    assert not d.saturated.any()


def test_the_error_is_reference_minus_measurement_away_from_zero() -> None:
    """PID (kp only): q = 0.2, q_r = 0.3 gives kp·(+0.1), q = 0.3, q_r = 0.2 gives kp·(−0.1) on every joint."""
    kp = np.arange(1.0, 8.0)
    ctrl = PidController(PidGains(kp=kp, ki=np.zeros(7), kd=np.zeros(7)))
    z = np.zeros(7)
    np.testing.assert_allclose(ctrl.step(np.full(7, 0.2), z, np.full(7, 0.3), z, z, 0.01), kp * 0.1, rtol=1e-12)
    ctrl.reset()
    np.testing.assert_allclose(ctrl.step(np.full(7, 0.3), z, np.full(7, 0.2), z, z, 0.01), -kp * 0.1, rtol=1e-12)
