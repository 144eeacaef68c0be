"""baxter_dac.assembly: the ×factor rule of every tuned law and the derived variants (detuned, adaptation off)."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_dac.assembly import (
    ADAPTATION_RATES,
    DERIVED_VARIANTS,
    SCALED_GAINS,
    make_controller,
    scale_gains,
    variant_scenario,
)
from baxter_dac.scenario import Scenario
from baxter_model.errors import ConfigError


def test_scale_gains_scales_exactly_the_rule_of_each_law() -> None:
    """scale_gains multiplies the gains of SCALED_GAINS (lists and scalars) and leaves every other value alone."""
    values = {"dac.p2": [1.0] * 7, "dac.delta": [2.0] * 7, "dac.alpha1": [3.0] * 7, "tde.mbar_scale": 0.2,
              "pid.kp": [4.0] * 7}
    dac = scale_gains("dac", values, 1.5)
    assert dac["dac.p2"] == [1.0] * 7 and dac["dac.delta"] == [3.0] * 7 and dac["dac.alpha1"] == [4.5] * 7
    assert dac["pid.kp"] == [4.0] * 7  # not the DAC's
    assert scale_gains("tde", values, 0.5)["tde.mbar_scale"] == pytest.approx(0.1)
    assert scale_gains("pid", values, 0.5)["pid.kp"] == [2.0] * 7
    assert values["dac.delta"] == [2.0] * 7  # the input is not changed
    with pytest.raises(ConfigError, match="scale_gains: expected one of"):
        scale_gains("acp", values, 2.0)
    assert set(SCALED_GAINS["dac"]) == {f"dac.{n}" for n in ("delta", "rho", "alpha1", "beta1", "alpha2", "beta2",
                                                             "gamma1", "lambda1", "gamma2", "lambda2")}


def test_the_margin_variant_is_dacgains_scaled() -> None:
    """dac_tuned_x1.5 runs exactly DacGains.scaled(1.5) of the tuned gains (the former margin kind)."""
    scen = Scenario.load("bench_nominal.yaml")
    tuned = variant_scenario("dac_tuned", scen).dac_gains().scaled(1.5)
    ctrl = make_controller("dac_tuned_x1.5", scen)
    from baxter_dac.controllers.dac import GAIN_NAMES, INITIAL_NAMES, ROBUST_NAMES

    for n in GAIN_NAMES + INITIAL_NAMES + ROBUST_NAMES:
        np.testing.assert_array_equal(getattr(ctrl.gains, n), getattr(tuned, n), err_msg=n)


def test_adaptation_off_zeroes_the_rates_and_keeps_f() -> None:
    """dac_tuned_noadapt: every adaptation rate 0; p2, p3, δ, ρ (f, the PID of eq. 23) as tuned."""
    scen = Scenario.load("bench_nominal.yaml")
    tuned = variant_scenario("dac_tuned", scen).dac_gains()
    off = make_controller("dac_tuned_noadapt", scen).gains
    for n in ADAPTATION_RATES:
        assert not np.any(getattr(off, n.removeprefix("dac."))), n
    for n in ("p2", "p3", "delta", "rho"):
        np.testing.assert_array_equal(getattr(off, n), getattr(tuned, n))


@pytest.mark.parametrize("kind", [k for k, (_, f, _off) in DERIVED_VARIANTS.items() if f != 1.0])
def test_every_detuned_variant_scales_its_tuned_law(kind: str) -> None:
    """<tuned>_x<f>: the tuned controller's step with every scaled gain ×f differs from the tuned one's."""
    scen = Scenario.load("bench_nominal.yaml")
    tuned_kind, factor, adaptation_off = DERIVED_VARIANTS[kind]
    q = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    args = (q, np.zeros(7), q + 0.01, np.zeros(7), np.zeros(7), 0.01)
    a, b = make_controller(kind, scen).step(*args), make_controller(tuned_kind, scen).step(*args)
    if adaptation_off:
        off = make_controller(kind, scen).gains
        assert not any(np.any(getattr(off, n.removeprefix("dac."))) for n in ADAPTATION_RATES)
        np.testing.assert_array_equal(off.delta, factor * make_controller(tuned_kind, scen).gains.delta)
    assert np.all(np.isfinite(a)) and not np.allclose(a, b)
    if tuned_kind == "pid_tuned":  # linear in its gains: the first step is exactly ×factor
        np.testing.assert_allclose(a, factor * b, rtol=1e-12)
