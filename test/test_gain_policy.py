"""Tests of the run-time gain rule: a ceiling from the start values, a step limit, an interval."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baxter_dac.controllers.dac import TABLE2
from baxter_dac.gain_policy import SIGMA_CEILING, GainPolicy, GainRule

FACTOR = 2.0
INTERVAL = 1.0


def _policy() -> GainPolicy:
    return GainPolicy(dataclasses.asdict(TABLE2), FACTOR, INTERVAL)


def _cur() -> dict:
    return dataclasses.asdict(TABLE2)


def test_doublings_in_steps_stop_at_the_ceiling() -> None:
    """Allowed doublings once a second reach ×factor from the start and no further (×1024 had been reached)."""
    pol, cur, t = _policy(), _cur(), 0.0
    accepted = 0
    for _ in range(10):
        new = {"alpha1": cur["alpha1"] * 2.0}
        v = pol.judge(cur, new, t)
        if v.ok:
            cur.update(new)
            pol.accepted(t)
            accepted += 1
        t += INTERVAL
    assert accepted == 1
    assert np.allclose(cur["alpha1"], TABLE2.alpha1 * FACTOR)


@pytest.mark.parametrize("name", ["alpha1", "beta1", "alpha2", "beta2", "gamma1", "lambda1", "gamma2", "lambda2",
                                  "p2", "p3", "delta", "rho"])
def test_every_gain_has_a_ceiling_on_both_sides(name: str) -> None:
    """Just inside ×factor and ×1/factor of the start value accepted; just outside refused as CEILING."""
    ref = np.asarray(getattr(TABLE2, name), dtype=float)
    eps = 1e-9
    # the current value sits at the edge, so the step rule is not what refuses
    for scale, ok in ((FACTOR * (1 - eps), True), (FACTOR * (1 + eps), False),
                      (1 / FACTOR * (1 + eps), True), (1 / FACTOR * (1 - eps), False)):
        cur = _cur()
        cur[name] = ref * (FACTOR if scale > 1 else 1 / FACTOR)
        v = _policy().judge(cur, {name: ref * scale}, 10.0)
        assert v.ok is ok, (name, scale, v)
        if not ok:
            assert v.rule is GainRule.CEILING and f"{name}[0]" in v.text


def test_the_step_rule_is_judged_against_the_gains_in_force() -> None:
    """From ×0.5 of the start, ×2.01 in one set is refused as STEP although within the ceiling."""
    cur = _cur()
    cur["alpha1"] = TABLE2.alpha1 * 0.5
    v = _policy().judge(cur, {"alpha1": TABLE2.alpha1 * 0.5 * 2.01}, 10.0)
    assert v.rule is GainRule.STEP and "exceeds the factor 2" in v.text
    assert _policy().judge(cur, {"alpha1": TABLE2.alpha1 * 0.5 * 1.99}, 10.0).ok


def test_a_sign_flip_and_a_gain_from_zero_are_refused() -> None:
    """A negative rate (within |ratio|) is SIGN; an initial value that started at 0 stays 0."""
    pol = _policy()
    v = pol.judge(_cur(), {"beta1": -TABLE2.beta1}, 10.0)
    assert v.rule is GainRule.SIGN
    v = pol.judge(_cur(), {"k1_0": np.full(7, 1e-6)}, 10.0)
    assert v.rule is GainRule.FROM_ZERO
    assert pol.judge(_cur(), {"k1_0": np.zeros(7)}, 10.0).ok


def test_bounds_may_only_be_lowered_and_leakage_only_raised() -> None:
    """k1_max: lowering accepted, raising or 0 refused; sigma_k1 from 0: up to the ceiling, not beyond."""
    ref = GainPolicy({"k1_max": np.full(7, 100.0), "sigma_k1": np.zeros(7)}, FACTOR, INTERVAL)
    cur = {"k1_max": np.full(7, 100.0), "sigma_k1": np.zeros(7)}
    assert ref.judge(cur, {"k1_max": np.full(7, 1.0)}, 10.0).ok
    assert ref.judge(cur, {"k1_max": np.full(7, 100.0 + 1e-9)}, 10.0).rule is GainRule.BOUND_RAISED
    assert ref.judge(cur, {"k1_max": np.zeros(7)}, 10.0).rule is GainRule.BOUND_RAISED
    assert ref.judge(cur, {"sigma_k1": np.full(7, SIGMA_CEILING)}, 10.0).ok
    assert ref.judge(cur, {"sigma_k1": np.full(7, SIGMA_CEILING * (1 + 1e-9))}, 10.0).rule is GainRule.CEILING
    up = GainPolicy({"sigma_k1": np.full(7, 1.0)}, FACTOR, INTERVAL)
    assert up.judge({"sigma_k1": np.full(7, 1.0)}, {"sigma_k1": np.full(7, 0.999)}, 10.0).rule is GainRule.LEAK_LOWERED


def test_a_change_sooner_than_the_interval_is_refused() -> None:
    """Just before the interval: TOO_SOON; just after: accepted."""
    pol = _policy()
    pol.accepted(5.0)
    new = {"alpha1": TABLE2.alpha1 * 1.5}
    assert pol.judge(_cur(), new, 5.0 + INTERVAL * (1 - 1e-6)).rule is GainRule.TOO_SOON
    assert pol.judge(_cur(), new, 5.0 + INTERVAL).ok
