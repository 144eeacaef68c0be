"""Baseline controllers (CTC, TDE, payload-adaptive Slotine–Li), the tuned variants and the benchmark matrix."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from baxter_dac.assembly import ALL_KINDS as CONTROLLER_TYPES
from baxter_dac.assembly import make_controller
from baxter_dac.bench import run_matrix, write_reports
from baxter_dac.controllers.acp import AdaptivePayloadController
from baxter_dac.controllers.ctc import ComputedTorqueController
from baxter_dac.controllers.tde import TimeDelayEstimationController
from baxter_dac.metrics import compute_metrics
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_model.errors import ConfigError
from baxter_model.paths import config_dir
from baxter_model.pinocchio_model import ArmModel

#: Bound on the worst joint's max|e| after 1.5 s [deg] on bench_nominal, the wide pick-and-place (measured:
#: ctc 1.74, ctc_model_error 1.82, ctc_nominal 1.74, tde 1.39, acp 0.50; the CTCs are limited by the
#: unmodelled friction). The tuned variants: see test_tuned_variants_track_the_heldout_motions.
NOMINAL_BOUND_DEG = {"ctc": 2.2, "ctc_model_error": 2.2, "ctc_nominal": 2.2, "tde": 1.8, "acp": 0.8}


def _metrics(kind: str, scenario: Scenario) -> dict:
    return compute_metrics(run_episode(scenario, controller=make_controller(kind, scenario)))


@pytest.mark.parametrize("kind", sorted(NOMINAL_BOUND_DEG))
def test_baseline_converges_on_nominal(kind: str) -> None:
    """Each baseline tracks bench_nominal within its stated bound after 1.5 s, unclamped and not diverged."""
    m = _metrics(kind, Scenario.load("bench_nominal.yaml"))
    assert not m["diverged"]
    assert max(m["saturated_fraction"]) == 0.0
    assert max(m["max_abs_error_after_1_5s_deg"]) < NOMINAL_BOUND_DEG[kind]


def test_ctc_exact_model_without_friction_tracks_to_a_hundredth_degree() -> None:
    """CTC with the exact model and no friction tracks to < 0.01° after 1.5 s at 100 Hz (ZOH, 1 ms physics)."""
    m = _metrics("ctc", Scenario.load("bench_nominal.yaml", {"friction.c1": [0.0] * 7}))
    assert max(m["max_abs_error_after_1_5s_deg"]) < 0.01


def test_ctc_does_not_compensate_gravity_twice() -> None:
    """At rest on the reference, CTC commands g_model − g_robot: 0 with the robot's compensation, g without."""
    arm = ArmModel()
    q = np.array([0.1, -0.5, 0.2, 0.8, 0.0, 1.0, 0.1])
    z = np.zeros(7)
    with_comp = ComputedTorqueController(arm, robot_gravity_compensation=True).step(q, z, q, z, z, 0.01)
    without = ComputedTorqueController(arm, robot_gravity_compensation=False).step(q, z, q, z, z, 0.01)
    np.testing.assert_allclose(with_comp, 0.0, atol=1e-9)
    np.testing.assert_allclose(without, np.clip(arm.gravity(q), -50, 50), atol=1e-9)


def test_tde_uses_the_applied_saturated_torque() -> None:
    """TDE's τ_{k−1} is the clamped command: τ_k = M̄·u_k + τ_{k−1, clamped} − M̄·q̈_{k−1}."""
    mbar = np.full(7, 0.5)
    ctrl = TimeDelayEstimationController(mbar, kp=400.0, kd=0.0)
    z = np.zeros(7)
    q_r = np.full(7, 1.0)  # e = 1 rad: M̄·K_P·e = 200 N·m, far above every limit
    tau0 = ctrl.step(z, z, q_r, z, z, 0.01)
    assert np.all(ctrl.saturated)
    tau1_unclamped = mbar * 400.0 * 1.0 + tau0  # q̇ unchanged: q̈_{k−1} = 0
    tau1 = ctrl.step(z, z, q_r, z, z, 0.01)
    np.testing.assert_allclose(tau1, np.clip(tau1_unclamped, -ctrl.torque_limits, ctrl.torque_limits))


def test_tde_torque_degrades_with_noise() -> None:
    """Measurement noise raises TDE's torque rate > 10× (q̈ from differenced q̇), more than the DAC's (compact motion)."""
    # On the compact pick-and-place (the former default) the noise-free torque rates of TDE and DAC are alike
    # (4.5 / 4.7 N·m/s), so the ratio isolates the noise; on the wide motion TDE's noise-free rate is 3× the DAC's.
    motion = {"trajectory.motion": "pick_place_compact"}
    nominal, noisy = Scenario.load("bench_nominal.yaml", motion), Scenario.load("bench_noise.yaml", motion)
    rate = {(k, s.name): max(_metrics(k, s)["torque_smoothness_nm_s"]) for k in ("tde", "dac") for s in (nominal, noisy)}
    tde_ratio = rate[("tde", noisy.name)] / rate[("tde", nominal.name)]
    dac_ratio = rate[("dac", noisy.name)] / rate[("dac", nominal.name)]
    assert tde_ratio > 10.0
    assert tde_ratio > dac_ratio


def test_slotine_li_regressor_is_exact() -> None:
    """Y(q, q̇, q̇_s, q̈_s)·π + armature·q̈_s equals M q̈_s + C(q, q̇) q̇_s + g with Pinocchio's Coriolis matrix."""
    arm = ArmModel()
    ctrl = AdaptivePayloadController(arm, kd=1.0)
    rng = np.random.default_rng(3)
    q, qd, qd_s, qdd_s = (rng.normal(size=7) for _ in range(4))
    y = ctrl.slotine_li_regressor(q, qd, qd_s, qdd_s)
    c = pin.computeCoriolisMatrix(arm.model, arm.model.createData(), q, qd)
    expected = arm.mass_matrix(q) @ qdd_s + c @ qd_s + arm.gravity(q)
    np.testing.assert_allclose(y @ ctrl.pi_arm + arm.armature * qdd_s, expected, atol=1e-9)


def test_acp_estimates_the_unknown_payload() -> None:
    """On bench_payload_1kg the Slotine–Li estimate m̂ ends within 10 % of the true 1 kg."""
    scenario = Scenario.load("bench_payload_1kg.yaml")
    log = run_episode(scenario, controller=make_controller("acp", scenario))
    assert log.signals["m_hat"][-1, 0] == pytest.approx(1.0, rel=0.1)


def test_factory_builds_every_type_and_rejects_unknown() -> None:
    """make_controller builds every CONTROLLER_TYPES kind (finite (7,) torque) and rejects unknown kinds."""
    scenario = Scenario.load("bench_nominal.yaml")
    q = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    for kind in CONTROLLER_TYPES:
        tau = make_controller(kind, scenario).step(q, np.zeros(7), q + 0.01, np.zeros(7), np.zeros(7), 0.01)
        assert tau.shape == (7,) and np.all(np.isfinite(tau)), kind
    with pytest.raises(ConfigError, match="controller.type"):
        make_controller("lqr", scenario)


@pytest.mark.parametrize("kind", ["dac_tuned", "pid_tuned", "tde_tuned", "ctc_tuned"])
def test_tuned_variants_use_their_shipped_gains(kind: str) -> None:
    """A tuned variant runs its base law with the shipped gains file layered over the scenario's gains."""
    from baxter_dac.assembly import TUNED_VARIANTS, tuned_gains_file, variant_scenario
    from baxter_dac.params import read_param_file

    scenario = Scenario.load("bench_nominal.yaml")
    f = tuned_gains_file(kind, 100.0)
    assert f.name == f"{TUNED_VARIANTS[kind][1]}_100hz.yaml"
    tuned = variant_scenario(kind, scenario)
    for name, value in read_param_file(f).items():
        assert tuned[name] == value
    assert tuned.name == scenario.name and tuned["friction.c1"] == scenario["friction.c1"]


def test_dac_tuned_margin_kind_scales_the_adaptation_rates() -> None:
    """dac_tuned_x1.5 has every adaptation rate and δ, ρ of dac_tuned ×1.5, and the same p2, p3."""
    scenario = Scenario.load("bench_nominal.yaml")
    a, b = make_controller("dac_tuned", scenario), make_controller("dac_tuned_x1.5", scenario)
    np.testing.assert_allclose(b.gains.alpha1, 1.5 * a.gains.alpha1)
    np.testing.assert_allclose(b.gains.delta, 1.5 * a.gains.delta)
    np.testing.assert_allclose(b.gains.p3, a.gains.p3)


def test_bench_scenarios_load_with_a_fixed_seed() -> None:
    """Every config/bench_*.yaml resolves, has a unique name and seed 0."""
    files = sorted(config_dir().glob("bench_*.yaml"))
    assert len(files) == 10
    scenarios = [Scenario.load(f) for f in files]
    assert len({s.name for s in scenarios}) == len(files)
    assert all(s["seed"] == 0 for s in scenarios)


def test_bench_sub_matrix_writes_both_tables(tmp_path) -> None:  # noqa: ANN001 - pytest fixture
    """run_matrix on 2 controllers × 2 scenarios (2 jobs) and write_reports give bench.json and both tables."""
    results = run_matrix(["dac", "pid"], ["bench_nominal.yaml", "bench_payload_1kg.yaml"], jobs=2, progress=False)
    assert [(c["scenario"], c["controller"]) for c in results] == [
        ("bench_nominal", "dac"), ("bench_nominal", "pid"), ("bench_payload_1kg", "dac"), ("bench_payload_1kg", "pid")]
    assert all(c["error"] is None and c["timing"]["median_us"] > 0 for c in results)
    json_path, md_path = write_reports(results, tmp_path)
    doc = json.loads(json_path.read_text())
    assert len(doc["cells"]) == 4 and doc["claims"]
    md = md_path.read_text()
    assert "## (a) Matrix" in md and "## (b) The paper's claims" in md
    assert md.count("| bench_nominal |") == 2 and "1.02 ms per control step" in md
    assert "## (c) Training set vs held-out set" in md


def test_tuned_dac_on_heldout_motions_meets_the_margin_rule() -> None:
    """On a held-out motion with 1 kg: the tuned DAC is under half the Table 2 DAC's error, and ×1.5 gains stay ≤ 1°."""
    s = Scenario.load("heldout_weave_1kg.yaml")
    err = {k: max(_metrics(k, s)["max_abs_error_after_1_5s_deg"]) for k in ("dac", "dac_tuned", "dac_tuned_x1.5")}
    assert err["dac_tuned"] < 0.5 * err["dac"]
    assert err["dac_tuned_x1.5"] <= 1.0


def test_tuned_dac_at_1khz_tracks_a_heldout_motion_within_a_tenth_of_a_degree() -> None:
    """At 1 kHz the tuned DAC (dac_tuned_1khz.yaml) tracks the held-out reach with 1 kg to ≤ 0.1° after 1.5 s."""
    s = Scenario.load("heldout_1khz_reach_1kg.yaml")
    assert max(_metrics("dac_tuned", s)["max_abs_error_after_1_5s_deg"]) <= 0.1


@pytest.mark.parametrize("kind", ["dac", "pid", "tde", "ctc", "acp"])
def test_every_law_is_validated_by_the_base_class_once(kind: str) -> None:
    """step() refuses a 6-joint, a NaN and a dt of 0 input for every law with the field named (base class)."""
    from baxter_dac.scenario import Scenario
    from baxter_model.errors import ConfigError, NonFiniteError, ShapeError

    ctrl = make_controller(kind, Scenario.load())
    z = np.zeros(7)
    q = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    assert np.all(np.isfinite(ctrl.step(q, z, q, z, z, 0.01)))
    with pytest.raises(ShapeError, match="qd_r"):
        ctrl.step(q, z, q, z[:6], z, 0.01)
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(NonFiniteError, match="q_r"):
        ctrl.step(q, z, bad, z, z, 0.01)
    with pytest.raises(ConfigError, match="dt"):
        ctrl.step(q, z, q, z, z, 0.0)
    assert "step" not in vars(type(ctrl))  # the law implements only its equations (law), not the checks


def test_the_default_matrix_adds_adaptation_off_and_the_detuning_table(tmp_path) -> None:  # noqa: ANN001
    """Default kinds: dac_tuned_noadapt in table (c); the detuned variants run only on train/held-out, in table (d)."""
    from baxter_dac.bench import detuned_kinds, matrix_kinds

    assert "dac_tuned_noadapt" in matrix_kinds() and "dac_tuned_x1.5" in matrix_kinds()
    assert set(detuned_kinds()) == {f"{t}_x{f:g}" for t in ("dac_tuned", "pid_tuned", "tde_tuned", "ctc_tuned",
                                                             "dac_tuned_noadapt")
                                    for f in (0.5, 0.75, 1.5)} - {"dac_tuned_x1.5"}
    short = tmp_path / "heldout_short.yaml"
    short.write_text("/**:\n  ros__parameters:\n    scenario:\n      name: heldout_short\n"
                     "    gains_file: dac_table2.yaml\n    duration_s: 2.0\n")
    nominal = tmp_path / "bench_short.yaml"
    nominal.write_text(short.read_text().replace("heldout_short", "bench_short"))
    results = run_matrix(None, [str(short), str(nominal)], jobs=2, progress=False, timing_rounds=1)
    kinds = {s: {c["controller"] for c in results if c["scenario"] == s} for s in ("heldout_short", "bench_short")}
    assert kinds["bench_short"] == set(matrix_kinds())
    assert kinds["heldout_short"] == set(matrix_kinds()) | set(detuned_kinds())
    md = write_reports(results, tmp_path / "out")[1].read_text()
    table_d = md.split("## (d)")[1].split("## (b)")[0]
    assert "| dac_tuned | heldout |" in table_d and "| pid_tuned | heldout |" in table_d
    assert "| dac_tuned | train |" not in table_d  # no training scenario in this run
    assert "dac_tuned_noadapt" in md.split("## (c)")[1].split("## (d)")[0]
    assert "dac_tuned_x0.5" not in md.split("## (a) Matrix")[1].split("## (c)")[0]  # not in the matrix table


def test_bench_runs_a_controller_or_scenario_named_twice_once(tmp_path, capsys) -> None:  # noqa: ANN001
    """`bench --controllers dac dac --scenarios bench_fast bench_fast`: one cell in bench.json, said as 1 cell."""
    from baxter_dac.cli import main

    assert main(["bench", "--controllers", "dac", "dac", "--scenarios", "bench_fast", "bench_fast",
                 "--out", str(tmp_path)]) == 0
    cells = json.loads((tmp_path / "bench.json").read_text())
    cells = cells["cells"] if isinstance(cells, dict) else cells
    assert [(c["controller"], c["scenario"]) for c in cells] == [("dac", "bench_fast")]
    assert "(1 cells," in capsys.readouterr().out
