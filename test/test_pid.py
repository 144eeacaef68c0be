"""Tests of the decentralized PID (ros2_control effort-mode form, eq. 23 gains)."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_dac.controllers import PidController, PidGains
from baxter_dac.controllers.dac import TABLE2
from baxter_model.errors import ConfigError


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
