"""Scenario assembly: build any controller of the package from a scenario's parameters.

This is the layer between the pure control laws (:mod:`baxter_dac.controllers`, which import
nothing from the applications) and the applications (simulate, bench, tune, the ROS nodes).
Each ``*_from_scenario`` builder reads the scenario's parameters (``controller.torque_limits``,
``dac.*``, ``pid.*``, ``tde.*``, ``ctc.*``, the model options and the reference's start
posture) and returns a ready controller.

Tuned variants (``dac_tuned``, ``pid_tuned``, ``tde_tuned``, ``ctc_tuned``) are the base law
with the gains of a shipped parameter file (``config/<kind>_tuned_<rate>.yaml``, produced by
``baxter-dac tune``, see :mod:`baxter_dac.tune`) layered over the scenario: see
:func:`variant_scenario`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baxter_dac import params as P
from baxter_dac.controllers.acp import AdaptivePayloadController, default_kd
from baxter_dac.controllers.base import Controller
from baxter_dac.controllers.ctc import ComputedTorqueController
from baxter_dac.controllers.dac import DecentralizedAdaptiveController
from baxter_dac.controllers.pid import PidController
from baxter_dac.controllers.tde import TimeDelayEstimationController, default_mbar
from baxter_dac.params import CONTROLLER_TYPES
from baxter_dac.scenario import Scenario
from baxter_model.errors import ConfigError
from baxter_model.paths import find_config
from baxter_model.pinocchio_model import ArmModel

#: Tuned variants: name -> (base controller kind, gains-file stem; ``_100hz``/``_1khz`` is appended).
TUNED_VARIANTS = {
    "dac_tuned": ("dac", "dac_tuned"),
    "pid_tuned": ("pid", "pid_tuned"),
    "tde_tuned": ("tde", "tde_tuned"),
    "ctc_tuned": ("ctc_nominal", "ctc_tuned"),
}
#: The tuned DAC with every adaptation rate and δ, ρ ×1.5 (``DacGains.scaled``): the margin check of the goals.
MARGIN_KIND = "dac_tuned_x1.5"
#: The tuned DAC with its adaptation rates 0: the ablation.
NO_ADAPTATION_KIND = "dac_tuned_noadapt"
#: The DAC's adaptation rates: set to 0 they leave f, the PID of eq. 23, alone (k1, k2, z1, z2 stay at 0).
ADAPTATION_RATES = tuple(f"dac.{n}" for n in ("alpha1", "beta1", "alpha2", "beta2", "gamma1", "lambda1", "gamma2",
                                              "lambda2"))
#: Gains a "×factor" rule scales, per base law: the DAC every rate and δ, ρ (``DacGains.scaled``: p2, p3 kept);
#: PID and CTC Kp, Ki, Kd; TDE M̄ (τ = M̄·(q̈_r + K_D ė + K_P e) + N̂: every feedback torque ×factor).
SCALED_GAINS = {
    "dac": ("dac.delta", "dac.rho", *ADAPTATION_RATES),
    "pid": ("pid.kp", "pid.ki", "pid.kd"),
    "ctc_nominal": ("ctc.kp", "ctc.ki", "ctc.kd"),
    "tde": ("tde.mbar_scale",),
}
#: Detuning factors of the bench's table (d): every tuned controller with all its gains ×factor.
DETUNE_FACTORS = (0.5, 0.75, 1.5)
#: Derived variants: name -> (tuned variant, gains factor, adaptation off). ``dac_tuned_noadapt``: the tuned DAC
#: with its adaptation rates 0 (the ablation), also detuned (``dac_tuned_noadapt_x0.5``, ...).
DERIVED_VARIANTS: dict[str, tuple[str, float, bool]] = {
    **{f"{v}_x{f:g}": (v, f, False) for v in TUNED_VARIANTS for f in DETUNE_FACTORS},
    NO_ADAPTATION_KIND: ("dac_tuned", 1.0, True),
    **{f"{NO_ADAPTATION_KIND}_x{f:g}": ("dac_tuned", f, True) for f in DETUNE_FACTORS},
}
#: Every name :func:`make_controller` and :func:`variant_scenario` accept.
ALL_KINDS = (*CONTROLLER_TYPES, *TUNED_VARIANTS, *DERIVED_VARIANTS)


def scale_gains(base_kind: str, values: dict[str, object], factor: float) -> dict[str, object]:
    """``values`` (parameter names → values) with the gains of :data:`SCALED_GAINS` of ``base_kind`` × ``factor``.

    Raises:
        ConfigError: if ``base_kind`` has no scaling rule.

    """
    if base_kind not in SCALED_GAINS:
        raise ConfigError(f"scale_gains: expected one of {list(SCALED_GAINS)}, got {base_kind!r}")
    names = SCALED_GAINS[base_kind]
    out = dict(values)
    for n in names:
        if n in out:
            v = out[n]
            out[n] = [factor * float(a) for a in v] if isinstance(v, (list, tuple, np.ndarray)) else factor * float(v)
    return out


def start_posture(scenario: Scenario) -> np.ndarray:
    """q0 [rad] (7,): the reference's first point."""
    traj = scenario.trajectory()
    return traj.sample(traj.start_time)[0]


def nominal_model(scenario: Scenario):  # noqa: ANN201 - baxter_model.pinocchio_model.ArmModel
    """The robot's nominal model (no payload) from the scenario's model options."""
    return ArmModel(scenario.model_options(payload=False))


def effective_inertia(scenario: Scenario) -> np.ndarray:
    """J_i = 1 / (M(q0)⁻¹)_ii [kg·m²] (7,) of the nominal model at the reference's start q0."""
    m = nominal_model(scenario).mass_matrix(start_posture(scenario))
    return 1.0 / np.diag(np.linalg.inv(m))


def _limits(scenario: Scenario) -> np.ndarray:
    return np.asarray(scenario["controller.torque_limits"], dtype=float)


def dac_from_scenario(scenario: Scenario) -> DecentralizedAdaptiveController:
    """DAC (eq. 5, 22) with the scenario's ``dac.*`` gains and anti-windup setting."""
    return DecentralizedAdaptiveController(scenario.dac_gains(), _limits(scenario),
                                           anti_windup=bool(scenario["controller.anti_windup"]))


def pid_from_scenario(scenario: Scenario) -> PidController:
    """Decentralized PID with the scenario's ``pid.*`` gains (default: eq. 23 of Table 2)."""
    return PidController(scenario.pid_gains(), _limits(scenario), anti_windup=str(scenario["pid.anti_windup"]))


def ctc_from_scenario(scenario: Scenario, model: str = "exact") -> ComputedTorqueController:
    """CTC with the scenario's ``ctc.kp/kd/ki`` and a model chosen by ``model``.

    ``"exact"``: the exact model, payload included (an oracle baseline; a mid-run payload
    change stays unknown). ``"error"``: link masses and inertias +20 % (``ArmModel.scaled(1.2)``)
    and no payload knowledge. ``"nominal"``: the robot's nominal model, no payload knowledge
    (the tuned decentralized-comparison CTC with integral action). Always g_robot = the nominal
    model, subtracted when ``gravity_compensation``.
    """
    nominal = nominal_model(scenario)
    if model == "exact":
        ctrl_model = ArmModel(scenario.model_options(payload=True))
    elif model == "error":
        ctrl_model = nominal.scaled(1.2)
    elif model == "nominal":
        ctrl_model = nominal
    else:
        raise ConfigError(f"ctc model: expected 'exact', 'error' or 'nominal', got {model!r}")
    return ComputedTorqueController(
        ctrl_model,
        kp=scenario["ctc.kp"],
        kd=scenario["ctc.kd"],
        ki=scenario["ctc.ki"],
        robot_gravity_compensation=bool(scenario["gravity_compensation"]),
        gravity_model=nominal,
        torque_limits=_limits(scenario),
    )


def tde_from_scenario(scenario: Scenario) -> TimeDelayEstimationController:
    """TDE: M̄ = ``tde.mbar_scale``·diag(M(q0)) of the nominal model at the reference's start, ``tde.kp/kd``."""
    mbar = default_mbar(nominal_model(scenario), start_posture(scenario), float(scenario["tde.mbar_scale"]))
    return TimeDelayEstimationController(mbar, kp=scenario["tde.kp"], kd=scenario["tde.kd"],
                                         torque_limits=_limits(scenario))


def acp_from_scenario(scenario: Scenario) -> AdaptivePayloadController:
    """Payload-adaptive Slotine–Li controller with the default gains, m̂(0) = 0.

    The model is the nominal arm (no payload); K_D from :func:`default_kd` at the
    reference's start; g_robot = that nominal model, subtracted when ``gravity_compensation``.
    """
    nominal = nominal_model(scenario)
    return AdaptivePayloadController(
        nominal,
        default_kd(nominal, start_posture(scenario)),
        robot_gravity_compensation=bool(scenario["gravity_compensation"]),
        torque_limits=_limits(scenario),
    )


def make_controller(kind: str, scenario: Scenario) -> Controller:
    """Controller ``kind`` (one of :data:`ALL_KINDS`) configured from ``scenario``.

    A tuned variant's gains file is layered over ``scenario`` first (:func:`variant_scenario`).

    Raises:
        ConfigError: unknown kind, or a tuned variant whose gains file is missing.

    """
    if kind in TUNED_VARIANTS:
        return make_controller(TUNED_VARIANTS[kind][0], variant_scenario(kind, scenario))
    if kind in DERIVED_VARIANTS:
        tuned_kind, factor, adaptation_off = DERIVED_VARIANTS[kind]
        tuned = variant_scenario(tuned_kind, scenario)
        base = TUNED_VARIANTS[tuned_kind][0]
        changed = scale_gains(base, {n: tuned[n] for n in SCALED_GAINS[base]}, factor) if factor != 1.0 else {}
        if adaptation_off:
            changed.update({n: [0.0] * 7 for n in ADAPTATION_RATES})
        return make_controller(base, Scenario(P.resolve({**tuned.params, **changed}), scenario.path))
    if kind == "dac":
        return dac_from_scenario(scenario)
    if kind == "pid":
        return pid_from_scenario(scenario)
    if kind == "ctc":
        return ctc_from_scenario(scenario, "exact")
    if kind == "ctc_model_error":
        return ctc_from_scenario(scenario, "error")
    if kind == "ctc_nominal":
        return ctc_from_scenario(scenario, "nominal")
    if kind == "tde":
        return tde_from_scenario(scenario)
    if kind == "acp":
        return acp_from_scenario(scenario)
    raise ConfigError(f"controller.type: expected one of {list(ALL_KINDS)}, got {kind!r}")


def tuned_gains_file(kind: str, rate_hz: float) -> Path:
    """The shipped gains file of tuned variant ``kind`` for ``rate_hz`` (1 kHz file at ≥ 500 Hz).

    Falls back to the 100 Hz file when no 1 kHz file ships for that variant.

    Raises:
        ConfigError: unknown variant, or no file at all.

    """
    if kind not in TUNED_VARIANTS:
        raise ConfigError(f"tuned variant: expected one of {list(TUNED_VARIANTS)}, got {kind!r}")
    stem = TUNED_VARIANTS[kind][1]
    names = [f"{stem}_1khz.yaml", f"{stem}_100hz.yaml"] if rate_hz >= 500 else [f"{stem}_100hz.yaml"]
    for n in names:
        p = find_config(n)
        if p.is_file():
            return p
    raise ConfigError(f"{kind}: no gains file {names[0]} in config/ (make it with `baxter-dac tune`)")


def variant_scenario(kind: str, scenario: Scenario) -> Scenario:
    """``scenario`` with the gains of tuned variant ``kind`` on top (unchanged for a base kind)."""
    if kind not in TUNED_VARIANTS:
        return scenario
    values = P.read_param_file(tuned_gains_file(kind, float(scenario["control_rate_hz"])))
    merged = {**scenario.params, **values}
    out = Scenario(P.resolve(merged), scenario.path)
    return out
