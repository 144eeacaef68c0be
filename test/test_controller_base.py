"""baxter_dac.controllers.base: the period check and the run-time torque clamp, each on both sides of its edge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baxter_dac.controllers import PidController, PidGains
from baxter_dac.controllers.base import check_dt
from baxter_dac.controllers.dac import TABLE2
from baxter_model.errors import BaxterDacError, ConfigError


@pytest.mark.parametrize("dt", [1e-9, 0.001, 0.01, 1.0, 2.5, 1e6])
def test_a_finite_positive_period_is_accepted_as_it_is(dt: float) -> None:
    """check_dt returns every finite dt > 0 unchanged, as a float (above 1 s too: no ceiling here)."""
    out = check_dt(dt)
    assert out == dt and type(out) is float
    assert check_dt(np.float32(0.5)) == 0.5 and check_dt("0.25") == 0.25


@pytest.mark.parametrize("dt", [0.0, -0.0, -1e-12, -1.0, math.inf, -math.inf, math.nan])
def test_a_zero_negative_or_non_finite_period_is_refused_with_its_value(dt: float) -> None:
    """check_dt refuses 0, −0, anything < 0, ±inf and nan with 'dt: expected a finite period > 0 s, got <dt>'."""
    with pytest.raises(ConfigError, match=r"^dt: expected a finite period > 0 s, got ") as err:
        check_dt(dt)
    assert str(err.value).endswith(str(float(dt)))


@pytest.mark.parametrize("dt", [None, "soon", [0.01]])
def test_a_period_that_is_no_number_is_refused_with_its_repr(dt: object) -> None:
    """check_dt refuses values float() cannot take, naming them by repr."""
    with pytest.raises(ConfigError, match=r"^dt: expected a finite period > 0 s, got ") as err:
        check_dt(dt)
    assert str(err.value).endswith(repr(dt))


def test_torque_limits_just_above_zero_are_taken_and_zero_is_refused() -> None:
    """set_torque_limits: 1e-12 N·m is a limit (outputs clamp to it); 0 or below on any joint is refused, limits kept."""
    ctrl = PidController(PidGains.from_dac(TABLE2))
    tiny = np.full(7, 1e-12)
    ctrl.set_torque_limits(tiny)
    tau = ctrl.step(np.zeros(7), np.zeros(7), np.full(7, 0.1), np.zeros(7), np.zeros(7), 0.01)
    np.testing.assert_array_equal(np.abs(tau), tiny)
    for bad in (0.0, -1.0):
        limits = np.full(7, 5.0)
        limits[3] = bad
        with pytest.raises(ConfigError, match=r"^torque_limits: expected 7 positive values$"):
            ctrl.set_torque_limits(limits)
        np.testing.assert_array_equal(ctrl.torque_limits, tiny)


def test_torque_limits_of_the_wrong_shape_are_refused_by_name() -> None:
    """set_torque_limits names the field in a shape or finiteness error (6 values, a nan)."""
    ctrl = PidController(PidGains.from_dac(TABLE2))
    with pytest.raises(BaxterDacError, match=r"^torque_limits: expected shape \(7,\), got \(6,\)$"):
        ctrl.set_torque_limits(np.ones(6))
    with pytest.raises(BaxterDacError, match=r"^torque_limits: non-finite value at index \[2\]$"):
        ctrl.set_torque_limits([1, 1, np.nan, 1, 1, 1, 1])


def _controllers() -> list:
    """A law that validates its inputs itself (PID) and one that checks its output (DAC)."""
    from baxter_dac.controllers.dac import DecentralizedAdaptiveController

    return [PidController(PidGains.from_dac(TABLE2)), DecentralizedAdaptiveController(TABLE2)]


def test_arrays_ok_is_true_only_for_seven_float64_arrays() -> None:
    """arrays_ok: (7,) float64 ndarrays only; a list, float32, int, (6,), (7, 1) or a subclass is not."""
    from baxter_dac.controllers.base import arrays_ok

    good = np.zeros(7)
    assert arrays_ok(good, good.copy(), good, good, good) and arrays_ok()
    for bad in ([0.0] * 7, np.zeros(7, dtype=np.float32), np.zeros(7, dtype=int), np.zeros(6), np.zeros((7, 1)),
                np.zeros(7).view(np.matrix)):
        assert not arrays_ok(bad), repr(bad)
        assert not arrays_ok(good, bad), repr(bad)
        assert not arrays_ok(bad, good), repr(bad)


_FIELDS = ("q", "qd", "q_r", "qd_r", "qdd_r")


def _args() -> list:
    q = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    return [q, np.zeros(7), q + 0.01, np.full(7, 0.02), np.full(7, 0.03)]


@pytest.mark.parametrize("field", range(5))
def test_a_non_finite_input_is_refused_by_name_on_every_law(field: int) -> None:
    """A nan or inf in any one input raises NonFiniteError naming that input, for the PID and the DAC alike."""
    from baxter_model.errors import NonFiniteError

    for ctrl in _controllers():
        for bad in (np.nan, np.inf):
            args = _args()
            args[field] = args[field].copy()
            args[field][4] = bad
            with pytest.raises(NonFiniteError, match=rf"^{_FIELDS[field]}: non-finite value at index \[4\]$"):
                ctrl.step(*args, 0.01)


def test_inputs_as_lists_give_the_same_torque_as_arrays() -> None:
    """Lists (each input in turn, then all) take the converting path and give exactly the arrays' torque."""
    for make in (lambda: _controllers()[0], lambda: _controllers()[1]):
        ref = make().step(*_args(), 0.01)
        for field in range(5):
            args = _args()
            args[field] = args[field].tolist()
            np.testing.assert_array_equal(make().step(*args, 0.01), ref)
        np.testing.assert_array_equal(make().step(*[a.tolist() for a in _args()], 0.01), ref)
        np.testing.assert_array_equal(make().step(*_args(), np.float64(0.01)), ref)


@pytest.mark.parametrize("dt", [0.0, -0.01, math.inf, math.nan, np.float64(-0.01), np.float64(0.0),
                                np.float64(math.inf), np.int64(-1)])
def test_an_invalid_period_is_refused_on_every_law_and_leaves_the_state(dt: object) -> None:
    """Dt ≤ 0, ±inf or nan (as float or numpy scalar) raises ConfigError naming it; the next valid step is as fresh."""
    for ctrl in _controllers():
        fresh = type(ctrl)(ctrl.gains) if hasattr(ctrl, "gains") else None
        with pytest.raises(ConfigError, match=r"^dt: expected a finite period > 0 s, got ") as err:
            ctrl.step(*_args(), dt)
        assert str(err.value).endswith(str(float(dt)))
        if fresh is not None:
            np.testing.assert_array_equal(ctrl.step(*_args(), 0.01), fresh.step(*_args(), 0.01))


def test_the_constructor_checks_its_torque_limits_as_set_torque_limits_does() -> None:
    """Controller(torque_limits=…): 0 on a joint refused, a wrong shape named; the saturated flags start bool False."""
    g = PidGains.from_dac(TABLE2)
    lim = np.full(7, 5.0)
    lim[6] = 0.0
    with pytest.raises(ConfigError, match=r"^torque_limits: expected 7 positive values$"):
        PidController(g, torque_limits=lim)
    with pytest.raises(BaxterDacError, match=r"^torque_limits: expected shape \(7,\), got \(3,\)$"):
        PidController(g, torque_limits=[1.0, 2.0, 3.0])
    c = PidController(g, torque_limits=np.full(7, 1e-12))
    assert c.saturated.dtype == bool and c.saturated.shape == (7,) and not c.saturated.any()


def test_saturate_clamps_each_joint_to_its_own_limit_and_marks_only_those_clamped() -> None:
    """saturate: beyond ±limit → ±limit and marked; exactly at ±limit or inside: unchanged and not marked."""
    from baxter_dac.controllers.base import saturate

    limits = np.array([50.0, 50.0, 50.0, 50.0, 15.0, 15.0, 15.0])
    tau = np.array([50.0, -50.0, 50.5, -60.0, 14.0, 15.0, -15.25])
    out, mask = saturate(tau, limits)
    np.testing.assert_array_equal(out, [50.0, -50.0, 50.0, -50.0, 14.0, 15.0, -15.0])
    assert mask.dtype == bool and mask.tolist() == [False, False, True, True, False, False, True]
    assert tau.tolist() == [50.0, -50.0, 50.5, -60.0, 14.0, 15.0, -15.25]  # the input is not changed


def test_a_law_that_keeps_no_saturation_of_its_own_starts_with_none_marked() -> None:
    """Controller.__init__: a user's law that never sets ``saturated`` reads 7 bool False flags, not floats or None."""
    from baxter_dac.controllers.base import Controller

    class Zero(Controller):
        def reset(self) -> None:
            """Nothing to reset."""

        def law(self, q, qd, q_r, qd_r, qdd_r, dt):  # noqa: ANN001, ANN202
            return np.zeros(7)

    ctrl = Zero()
    ctrl.step(*_args(), 0.01)
    assert ctrl.saturated.dtype == bool and ctrl.saturated.shape == (7,) and not ctrl.saturated.any()
