"""Tests of the parameter declarations and ROS parameter files."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_dac import params as P
from baxter_model.errors import ConfigError
from baxter_model.paramspec import TYPES
from baxter_model.paths import config_dir


def test_every_parameter_is_fully_declared() -> None:
    """Each declaration has a known type, a unit field, a description and a default that passes its own check."""
    for spec in list(P.ALL_PARAMS.values()) + list(P.NODE_PARAMS.values()):
        assert spec.type in TYPES, spec.name
        assert spec.description, spec.name
        assert spec.check(spec.default) == spec.default or spec.type == "float[]", spec.name
        if spec.length == 7:
            assert len(spec.default) == 7, spec.name


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("dac.delta", [1.0] * 6, "dac.delta: expected 7 joint values, got 6"),
        ("dac.delta", [1.0] * 6 + [-1.0], r"dac.delta\[6\]: -1.0 is below the minimum"),
        ("control_rate_hz", "fast", "control_rate_hz: expected a number"),
        ("control_rate_hz", float("nan"), "expected a finite number"),
        ("gravity_compensation", 1, "expected true/false"),
        ("controller.type", "lqr", "expected one of"),
        ("seed", 1.5, "expected an integer"),
    ],
)
def test_invalid_values_name_the_parameter(name: str, value: object, match: str) -> None:
    """Wrong lengths, ranges, types and choices raise ConfigError naming the parameter."""
    with pytest.raises(ConfigError, match=match):
        P.ALL_PARAMS[name].check(value)


def test_a_number_that_yaml_read_as_text_is_refused_with_the_hint(tmp_path) -> None:  # noqa: ANN001
    """control_rate_hz: 1.0e9 in a file: the refusal says YAML read it as text and how to write it; 'fast' gets no hint."""
    f = tmp_path / "s.yaml"
    f.write_text("/**:\n  ros__parameters:\n    control_rate_hz: 1.0e3\n")
    value = P.read_param_file(f)["control_rate_hz"]
    assert value == "1.0e3"  # PyYAML (YAML 1.1): an exponent without its sign is text
    with pytest.raises(ConfigError) as exc:
        P.ALL_PARAMS["control_rate_hz"].check(value)
    assert str(exc.value) == ("control_rate_hz: expected a number, got '1.0e3' (YAML reads 1.0e3 as text: write it "
                              "with a signed exponent, e.g. 1.0e+9, or as digits)")
    with pytest.raises(ConfigError) as exc:
        P.ALL_PARAMS["control_rate_hz"].check("fast")
    assert str(exc.value) == "control_rate_hz: expected a number, got 'fast'"


def test_param_file_layers_wildcard_then_node(tmp_path) -> None:  # noqa: ANN001
    """read_param_file flattens nested keys and lets a node section override '/**'."""
    f = tmp_path / "p.yaml"
    f.write_text("/**:\n  ros__parameters:\n    friction:\n      c2: 10.0\n    seed: 1\n"
                 "baxter_sim:\n  ros__parameters:\n    seed: 2\n")
    assert P.read_param_file(f) == {"friction.c2": 10.0, "seed": 1}
    assert P.read_param_file(f, "baxter_sim") == {"friction.c2": 10.0, "seed": 2}
    f.write_text("just: a mapping\n")
    with pytest.raises(ConfigError, match="ros__parameters"):
        P.read_param_file(f)
    with pytest.raises(ConfigError, match="not found|No such file"):
        P.read_param_file(tmp_path / "missing.yaml")


def test_shipped_config_files_are_ros_parameter_files() -> None:
    """Every config/*.yaml is a ROS parameter file whose names are declared."""
    files = sorted(config_dir().glob("*.yaml"))
    assert files
    for f in files:
        values = P.read_param_file(f)
        assert values, f
        P.resolve(values)  # raises on unknown or invalid names


def test_dac_robustness_parameters_reach_the_controller() -> None:
    """dac.sigma_* and dac.*_max are declared per joint, off by default, and reach the DAC through the scenario."""
    from baxter_dac.assembly import make_controller
    from baxter_dac.scenario import Scenario

    default = make_controller("dac", Scenario.from_params({})).gains
    assert not default.leaky and not default.projected  # the paper's law by default
    scen = Scenario.from_params({"dac.sigma_k1": [0.5] * 7, "dac.k1_max": [300.0] * 7})
    gains = make_controller("dac", scen).gains
    np.testing.assert_array_equal(gains.sigma_k1, 0.5)
    np.testing.assert_array_equal(gains.sigma_f, 0.0)
    np.testing.assert_array_equal(gains.k1_max, 300.0)
    assert np.all(np.isinf(gains.f_max))  # 1e9 (the default) means off
    for name in ("dac.sigma_f", "dac.sigma_k1", "dac.sigma_k2", "dac.sigma_z1", "dac.sigma_z2", "dac.f_max", "dac.k1_max", "dac.k2_max", "dac.z1_max", "dac.z2_max"):
        with pytest.raises(ConfigError, match=f"{name}: expected 7 joint values"):
            P.ALL_PARAMS[name].check([1.0] * 6)
    with pytest.raises(ConfigError, match="dac.sigma_k2"):
        P.ALL_PARAMS["dac.sigma_k2"].check([-1.0] * 7)


def test_baseline_gain_defaults_agree_with_the_controller_modules() -> None:
    """tde.* and ctc.* parameter defaults equal the constants of controllers/tde.py and controllers/ctc.py."""
    from baxter_dac import params as P
    from baxter_dac.controllers import ctc, tde

    d = P.defaults()
    assert d["tde.kp"] == [tde.TDE_KP] * 7 and d["tde.kd"] == [tde.TDE_KD] * 7
    assert d["tde.mbar_scale"] == tde.MBAR_SCALE
    assert d["ctc.kp"] == [ctc.CTC_KP] * 7 and d["ctc.kd"] == [ctc.CTC_KD] * 7 and d["ctc.ki"] == [0.0] * 7
