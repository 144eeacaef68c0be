"""Tests of the run-time gain rule: a ceiling from the start values, a step limit, an interval."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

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


def test_a_change_beyond_the_factor_is_refused_naming_gain_and_joint() -> None:
    """×1000 is refused naming gain and joint; ×2 passes; from 0 only 0 passes (initial values too)."""
    old = {"alpha1": np.full(7, 6000.0), "f0": np.zeros(7), "k1_0": np.full(7, 10.0), "rho": np.zeros(7)}
    policy = GainPolicy(old, 2.0, 0.0)
    v = policy.judge(old, {"alpha1": np.full(7, 6e6)}, 0.0)
    assert not v.ok and v.name == "alpha1" and v.joint == 0 and "alpha1[0]" in v.text
    assert policy.judge(old, {"alpha1": np.full(7, 12000.0), "f0": np.zeros(7), "k1_0": np.full(7, 20.0)}, 0.0).ok
    v = policy.judge(old, {"rho": np.full(7, 1.0)}, 0.0)
    assert not v.ok and v.rule is GainRule.FROM_ZERO
    v = policy.judge(old, {"k1_0": np.full(7, 1e12)}, 0.0)  # acts in the next period, so bounded as the rates
    assert not v.ok and "k1_0[0]" in v.text
    v = policy.judge(old, {"f0": np.full(7, 5.0)}, 0.0)
    assert not v.ok and v.rule is GainRule.FROM_ZERO and "f0[0]" in v.text


# ----- property: the rule as a relation (hypothesis) -----
_RATIO = st.floats(min_value=-8.0, max_value=8.0, allow_nan=False)
_REF = st.floats(min_value=1e-3, max_value=1e3) | st.floats(min_value=-1e3, max_value=-1e-3)


def _clear_of(x: float, edges: tuple[float, ...]) -> bool:
    """Whether ``x`` is more than 1e-7 (relative) from every edge: rounding decides nothing there."""
    return all(abs(x - e) > 1e-7 * max(1.0, abs(e)) for e in edges)


@settings(max_examples=300, deadline=None)
@given(ref=_REF, cur_ratio=st.floats(min_value=0.5, max_value=2.0), ratio=_RATIO, factor=st.sampled_from([1.5, 2.0]))
def test_a_gain_change_is_accepted_iff_within_the_factor_of_both_start_and_current(ref: float, cur_ratio: float,
                                                                                   ratio: float, factor: float) -> None:
    """For a gain: accepted iff new/start and new/current are both in [1/factor, factor] (so sign kept, never 0)."""
    assume(1 / factor <= cur_ratio <= factor)
    cur, new = ref * cur_ratio, ref * ratio
    assume(_clear_of(ratio, (factor, 1 / factor, 0.0)) and _clear_of(ratio / cur_ratio, (factor, 1 / factor)))
    pol = GainPolicy({"p2": np.full(7, ref)}, factor, 1.0)
    v = pol.judge({"p2": np.full(7, cur)}, {"p2": np.full(7, new)}, 5.0)
    expected = 1 / factor <= new / ref <= factor and 1 / factor <= new / cur <= factor
    assert v.ok is expected, (ref, cur, new, v)


@settings(max_examples=200, deadline=None)
@given(ref=st.floats(min_value=1e-3, max_value=1e3), ratio=_RATIO)
def test_a_bound_change_is_accepted_iff_lowered_and_positive(ref: float, ratio: float) -> None:
    """For a bound (``*_max``): accepted iff 0 < new <= start."""
    assume(_clear_of(ratio, (0.0, 1.0)))
    pol = GainPolicy({"k1_max": np.full(7, ref)}, 2.0, 1.0)
    v = pol.judge({"k1_max": np.full(7, ref)}, {"k1_max": np.full(7, ref * ratio)}, 5.0)
    assert v.ok is (0 < ratio <= 1), (ref, ratio, v)


@settings(max_examples=200, deadline=None)
@given(ref=st.sampled_from([0.0, 0.01, 1.0]), new=st.floats(min_value=-1.0, max_value=30.0))
def test_a_leakage_change_is_accepted_iff_raised_within_its_ceiling(ref: float, new: float) -> None:
    """For a leakage rate: accepted iff start <= new <= (factor × start, or SIGMA_CEILING from 0)."""
    top = 2.0 * ref if ref > 0 else SIGMA_CEILING
    assume(_clear_of(new, (ref, top)))
    pol = GainPolicy({"sigma_k1": np.full(7, ref)}, 2.0, 1.0)
    v = pol.judge({"sigma_k1": np.full(7, ref)}, {"sigma_k1": np.full(7, new)}, 5.0)
    assert v.ok is (ref <= new <= top), (ref, new, v)


@settings(max_examples=100, deadline=None)
@given(since=st.floats(min_value=0.0, max_value=3.0))
def test_a_change_is_judged_at_all_only_after_the_interval(since: float) -> None:
    """A valid change is accepted iff at least interval_s passed since the last accepted one."""
    assume(_clear_of(since, (INTERVAL,)))
    pol = _policy()
    pol.accepted(10.0)
    v = pol.judge(_cur(), {"alpha1": TABLE2.alpha1 * 1.1}, 10.0 + since)
    assert v.ok is (since >= INTERVAL), (since, v)
    assert v.ok or v.rule is GainRule.TOO_SOON


# ----- the verdict's record: every field of each refusal, and the exact edges (mutation survivors) -----
def _judge(ref: dict, new: dict, cur: dict | None = None, factor: float = 2.0, now: float = 5.0):  # noqa: ANN202
    pol = GainPolicy({k: np.asarray(v, dtype=float) for k, v in ref.items()}, factor, 1.0)
    return pol.judge(cur if cur is not None else ref, new, now)


@pytest.mark.parametrize(("ref", "cur", "new", "rule", "limit", "phrase"), [
    ({"k_max": [4.0, 4.0]}, None, {"k_max": [4.0, 5.0]}, GainRule.BOUND_RAISED, 4.0,
     "k_max[1]: 5 is not in (0, 4] (a bound may only be lowered from its start value at run time)"),
    ({"i_clamp": [4.0, 4.0]}, None, {"i_clamp": [4.0, 0.0]}, GainRule.BOUND_RAISED, 4.0,
     "i_clamp[1]: 0 is not in (0, 4]"),
    ({"sigma_a": [1.0, 1.0]}, None, {"sigma_a": [1.0, 0.5]}, GainRule.LEAK_LOWERED, 1.0,
     "sigma_a[1]: 0.5 is below its start value 1 (a leakage rate may only be raised at run time)"),
    ({"sigma_a": [1.0, 1.0]}, None, {"sigma_a": [1.0, 2.5]}, GainRule.CEILING, 2.0,
     "sigma_a[1]: 2.5 is above the ceiling 2 (×2 its start value)"),
    ({"sigma_a": [0.0, 0.0]}, None, {"sigma_a": [0.0, 11.0]}, GainRule.CEILING, SIGMA_CEILING,
     "sigma_a[1]: 11 is above the ceiling 10 (for a leakage that started at 0)"),
    ({"g": [0.0, 0.0]}, None, {"g": [0.0, 1.0]}, GainRule.FROM_ZERO, 0.0,
     "g[1]: started at 0 and stays 0 at run time (a ratio from 0 is unbounded; set it in the parameters file and "
     "restart)"),
    ({"g": [2.0, 2.0]}, None, {"g": [2.0, -2.0]}, GainRule.SIGN, 2.0, "g[1]: -2 has not the sign of its start value 2"),
    ({"g": [2.0, 2.0]}, {"g": [2.0, 1.0]}, {"g": [2.0, 3.0]}, GainRule.STEP, 2.0,
     "g[1]: change from 1 to 3 exceeds the factor 2 allowed per set (supervisor.max_gain_change); change it in steps"),
    ({"g": [2.0, 2.0]}, {"g": [2.0, 2.0]}, {"g": [2.0, 0.9]}, GainRule.STEP, 1.0, "exceeds the factor 2"),
    ({"g": [2.0, 2.0]}, {"g": [2.0, 3.0]}, {"g": [2.0, 4.5]}, GainRule.CEILING, 4.0,
     "g[1]: 4.5 is outside [1, 4], ×2 around its start value 2 (supervisor.max_gain_change, judged from the start "
     "so that steps cannot add up; restart with a new parameters file to go further)"),
    ({"g": [2.0, 2.0]}, {"g": [2.0, 1.5]}, {"g": [2.0, 0.9]}, GainRule.CEILING, 1.0, "outside [1, 4]"),
])
def test_each_refusal_names_its_rule_gain_joint_values_and_limit(ref, cur, new, rule, limit, phrase) -> None:  # noqa: ANN001
    """A refusal's verdict carries its rule, the gain and joint, the values in force and asked, the limit, the text."""
    v = _judge(ref, new, cur)
    name = next(iter(new))
    current = (cur or ref)[name][1]
    assert (v.rule, v.name, v.joint, v.old, v.new, v.limit) == (rule, name, 1, current, new[name][1], limit), v
    assert phrase in v.text and not v.ok, v.text


def test_the_exact_edges_are_inside() -> None:
    """Unchanged bound and leak, a leak at its ceiling, a gain at exactly ×f and ×1/f of start and of current: accepted."""
    assert _judge({"k_max": [4.0]}, {"k_max": [4.0]}).ok
    assert _judge({"sigma_a": [1.0]}, {"sigma_a": [1.0]}).ok and _judge({"sigma_a": [1.0]}, {"sigma_a": [2.0]}).ok
    assert _judge({"sigma_a": [0.0]}, {"sigma_a": [SIGMA_CEILING]}).ok
    for new in (4.0, 1.0):  # exactly ×2 and ×1/2 of start and of current (powers of 2: exact ratios)
        assert _judge({"g": [2.0]}, {"g": [new]}).ok, new
    assert _judge({"g": [2.0]}, {"g": [1.0]}, {"g": [2.0]}).ok and _judge({"g": [1.0]}, {"g": [1.0]}, {"g": [2.0]}).ok
    assert _judge({"g": [1.0]}, {"g": [1.0]}).ok  # no change at all


def test_a_refusal_too_soon_says_how_long_to_wait() -> None:
    """TOO_SOON: the limit is the interval, the text the time since and the time left."""
    pol = GainPolicy({"g": np.array([1.0])}, 2.0, 1.0)
    pol.accepted(10.0)
    v = pol.judge({"g": np.array([1.0])}, {"g": np.array([1.5])}, 10.25)
    assert (v.rule, v.limit) == (GainRule.TOO_SOON, 1.0)
    assert v.text == "gains were changed 0.25 s ago: wait 0.75 s (supervisor.gain_change_interval_s)", v.text


def test_names_outside_the_reference_are_skipped_not_the_end_of_the_judgement() -> None:
    """A name the reference lacks is skipped; a later name is still judged (and refused)."""
    v = _judge({"g": [1.0]}, {"other": [100.0], "g": [10.0]})
    assert v.rule is GainRule.STEP and v.name == "g"


def test_every_element_of_every_array_is_judged_and_a_missing_current_value_is_the_start_value() -> None:
    """The last element of an array is judged; a gain absent from ``current`` is judged against its start value."""
    v = _judge({"g": [1.0, 1.0, 1.0]}, {"g": [1.0, 1.0, 3.0]})
    assert (v.rule, v.joint) == (GainRule.STEP, 2)
    v = _judge({"g": [1.0, 1.0]}, {"g": [1.0, 1.9]}, cur={})
    assert v.ok  # against start 1: within ×2 (the step rule too)
    v = _judge({"g": [1.0, 1.0]}, {"g": [1.0, 2.1]}, cur={})
    assert (v.rule, v.old) == (GainRule.STEP, 1.0)


def test_a_current_value_of_zero_skips_the_step_rule_but_not_the_ceiling() -> None:
    """From a current 0 (a gain set to 0 in a file), the ceiling around the start value still holds."""
    assert _judge({"g": [1.0]}, {"g": [1.5]}, cur={"g": [0.0]}).ok
    assert _judge({"g": [1.0]}, {"g": [2.5]}, cur={"g": [0.0]}).rule is GainRule.CEILING


def test_a_policy_of_no_gains_accepts_anything_named_outside_it() -> None:
    """GainPolicy.of(None) has no reference (a law without gains): nothing is refused by it."""
    pol = GainPolicy.of(None, 2.0, 1.0)
    assert pol.reference == {} and pol.judge({}, {"g": np.array([1e9])}, 5.0).ok


def test_arrays_of_other_lengths_are_judged_on_their_common_part() -> None:
    """A shorter start, current or new array: the elements all three have are judged, nothing beyond, no error."""
    assert _judge({"g": [1.0, 1.0]}, {"g": [1.0, 1.0, 9.0]}).ok  # new longer than start
    assert _judge({"g": [1.0, 1.0]}, {"g": [1.0, 1.0, 9.0]}, cur={"g": [1.0, 1.0, 1.0]}).ok  # start the shortest
    assert _judge({"g": [1.0, 1.0, 1.0]}, {"g": [1.0, 1.0]}).ok  # new shorter
    assert _judge({"g": [1.0, 1.0, 1.0]}, {"g": [1.0, 1.0, 9.0]}, cur={"g": [1.0, 1.0]}).ok  # current shorter
    assert not _judge({"g": [1.0, 1.0, 1.0]}, {"g": [1.0, 9.0]}, cur={"g": [1.0, 1.0]}).ok


def test_a_step_refusal_names_the_bound_in_its_direction() -> None:
    """With factor 1.5 a step up is refused against current × 1.5, a step down against current / 1.5."""
    up = _judge({"g": [1.0]}, {"g": [1.6]}, factor=1.5)
    down = _judge({"g": [1.0]}, {"g": [0.6]}, factor=1.5)
    assert (up.rule, up.limit) == (GainRule.STEP, 1.5)
    assert down.rule is GainRule.STEP and down.limit == pytest.approx(1 / 1.5)


def test_a_policy_of_a_laws_gains_has_each_gain_as_its_reference_and_refuses_by_it() -> None:
    """GainPolicy.of(a gains dataclass): every field is a float reference; ×2.5 on one joint of one is refused."""
    pol = GainPolicy.of(TABLE2, 2.0, 1.0)
    assert set(pol.reference) == {f.name for f in dataclasses.fields(TABLE2)}
    for name, ref in pol.reference.items():
        assert ref.dtype == np.float64
        np.testing.assert_array_equal(ref, np.asarray(getattr(TABLE2, name), dtype=float).ravel())
    cur = {k: v.copy() for k, v in pol.reference.items()}
    new = cur["delta"].copy()
    new[3] *= 2.5
    verdict = pol.judge(cur, {"delta": new}, 5.0)
    assert not verdict.ok and verdict.name == "delta" and verdict.joint == 3
