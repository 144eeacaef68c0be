"""Closed-loop tests of the offline simulation, scenarios and the `simulate` command."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from baxter_dac.cli import main
from baxter_dac.metrics import compute_metrics
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_model.errors import ConfigError
from baxter_model.paths import config_dir

REQUIRED_KEYS = {
    "joint_names", "max_abs_error_after_1_5s_deg", "rms_error_deg", "peak_abs_torque_nm",
    "saturated_fraction", "diverged", "controller_step_us", "scenario",
}


@pytest.fixture(scope="module")
def paper_metrics() -> dict:
    return compute_metrics(run_episode(Scenario.load()))


def test_paper_scenario_tracks_within_bounds(paper_metrics: dict) -> None:
    """DAC with Table 2 at 100 Hz tracks the pick-and-place within 3° after 1.5 s, torques far below limits."""
    m = paper_metrics
    assert not m["diverged"]
    assert max(m["max_abs_error_after_1_5s_deg"]) < 3.0
    assert max(m["rms_error_deg"]) < 1.5
    assert all(p < 0.5 * lim for p, lim in zip(m["peak_abs_torque_nm"], m["torque_limits_nm"], strict=True))
    assert max(m["saturated_fraction"]) == 0.0


def test_dac_beats_its_equivalent_pid(paper_metrics: dict) -> None:
    """The adaptation lowers the worst error compared with the eq. 23 PID alone."""
    pid = compute_metrics(run_episode(Scenario.load("scenario_paper_pid.yaml")))
    assert max(paper_metrics["max_abs_error_after_1_5s_deg"]) < max(pid["max_abs_error_after_1_5s_deg"])


def test_deterministic_for_a_seed() -> None:
    """Two runs of the noisy scenario with the same seed give identical torques; another seed differs."""
    a = run_episode(Scenario.load("scenario_noise.yaml"))
    b = run_episode(Scenario.load("scenario_noise.yaml"))
    c = run_episode(Scenario.load("scenario_noise.yaml", {"seed": 1}))
    np.testing.assert_array_equal(a.tau, b.tau)
    assert not np.array_equal(a.tau, c.tau)


def test_one_kilohertz_control_works() -> None:
    """At 1 kHz the loop is stable and tracks at least as well as at 100 Hz."""
    m = compute_metrics(run_episode(Scenario.load(overrides={"control_rate_hz": 1000.0})))
    assert not m["diverged"]
    assert max(m["max_abs_error_after_1_5s_deg"]) < 3.0
    assert m["samples"] == 6001


def test_gravity_suppressed_needs_more_torque() -> None:
    """Without the robot's gravity compensation the commanded torque at S1 carries the arm's weight (> 20 N·m)."""
    m = compute_metrics(run_episode(Scenario.load(overrides={"gravity_compensation": False})))
    assert m["peak_abs_torque_nm"][1] > 20.0


def test_rate_must_divide_physics_step() -> None:
    """A control period that is not a whole number of physics steps is rejected."""
    with pytest.raises(ConfigError, match="control_rate_hz"):
        Scenario.load(overrides={"control_rate_hz": 300.0}).substeps  # noqa: B018


def test_shipped_scenarios_load() -> None:
    """Every shipped scenario file resolves against the parameter declarations."""
    files = sorted(config_dir().glob("scenario_*.yaml"))
    assert len(files) >= 4
    for f in files:
        Scenario.load(f)


def test_scenario_errors_name_the_parameter(tmp_path) -> None:  # noqa: ANN001
    """Unknown parameters and wrong array lengths raise ConfigError naming them."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    friction:\n      c1: [1.0, 2.0]\n")
    with pytest.raises(ConfigError, match="friction.c1: expected 7 joint values, got 2"):
        Scenario.load(bad)
    bad.write_text("/**:\n  ros__parameters:\n    control_rate: 100.0\n")
    with pytest.raises(ConfigError, match="control_rate: unknown parameter"):
        Scenario.load(bad)


def test_simulate_cli_contract(tmp_path) -> None:  # noqa: ANN001
    """`simulate --out DIR` writes metrics.json with the contract keys and the Figs. 3-8 PNGs."""
    assert main(["simulate", "--out", str(tmp_path), "--controller", "dac"]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert REQUIRED_KEYS <= set(m)
    assert len(m["joint_names"]) == 7 and len(m["rms_error_deg"]) == 7
    assert set(m["controller_step_us"]) >= {"median", "p99"}
    for name in ("fig3_tracking", "fig4_error", "fig5_torque", "fig6_k1", "fig7_z1", "fig8_z2"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_simulate_cli_rejects_bad_trajectory_file(tmp_path) -> None:  # noqa: ANN001
    """An invalid trajectory file exits non-zero with a message naming the field."""
    bad = tmp_path / "t.yaml"
    bad.write_text("joint_names: [right_s0]\npoints: [{time_from_start: 0, positions: [0]}]\n")
    proc = subprocess.run(
        [sys.executable, "-m", "baxter_dac.cli", "simulate", "--trajectory", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 2
    assert "expected 7 joint names, got 1" in proc.stderr


def test_venv_cli_entry_point_runs() -> None:
    """The set-up leaves a working `<venv>/bin/baxter-dac` (the README's entry point)."""
    from pathlib import Path

    exe = Path(sys.prefix) / "bin" / "baxter-dac"
    if not (Path(sys.prefix) / ".package.stamp").exists():
        pytest.skip("not the project venv made by scripts/setup.sh")
    proc = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "simulate" in proc.stdout and "demo" in proc.stdout


def test_command_delay_holds_the_previous_command_for_its_physics_steps() -> None:
    """command_delay_s: 0 is the lockstep episode; 2 ms changes the run a little; above 1 s is refused."""
    base = run_episode(Scenario.load(None, {"duration_s": 1.0}))
    same = run_episode(Scenario.load(None, {"duration_s": 1.0, "command_delay_s": 0.0}))
    late = run_episode(Scenario.load(None, {"duration_s": 1.0, "command_delay_s": 0.002}))
    assert np.array_equal(base.tau, same.tau)
    diff = np.max(np.abs(late.q_true - base.q_true))
    assert 0.0 < diff < np.radians(1.0)
    with pytest.raises(ConfigError):
        _ = Scenario.load(None, {"command_delay_s": 2.0}).delay_substeps  # above the declared range (1 s)


class _SpySim:
    """The real MuJoCo simulator, with the physics step at which each torque command arrived recorded."""

    def __init__(self, sim: object) -> None:
        self.sim, self.steps, self.arrivals = sim, 0, []

    def physics_step(self) -> None:
        self.sim.physics_step()
        self.steps += 1

    def command_torque(self, tau: np.ndarray) -> None:
        self.arrivals.append((self.steps, np.array(tau)))
        self.sim.command_torque(tau)

    def __getattr__(self, name: str) -> object:
        return getattr(self.sim, name)


@pytest.mark.parametrize("delay_s", [0.0, 0.003, 0.010, 0.025])
def test_a_command_acts_from_its_sample_plus_the_delay_even_beyond_a_period(delay_s: float) -> None:
    """command_delay_s longer than a period queues the commands: command k reaches the arm at k·T + delay."""
    from baxter_dac.simulate import build_simulator

    scen = Scenario.load(None, {"duration_s": 0.5, "command_delay_s": delay_s})
    spy = _SpySim(build_simulator(scen))
    log = run_episode(scen, simulator=spy)
    n_sub, n_delay = scen.substeps, scen.delay_substeps
    assert n_delay == round(delay_s / 0.001)
    arrived = [(s, tau) for s, tau in spy.arrivals]
    assert len(arrived) == sum(1 for k in range(len(log.t)) if k * n_sub + n_delay < spy.steps)
    for k, (step, tau) in enumerate(arrived):
        assert step == k * n_sub + n_delay
        np.testing.assert_array_equal(tau, log.tau[k])


def test_states_at_a_lower_rate_step_the_loop_only_when_they_arrive() -> None:
    """state_rate_hz 100 at 1 kHz: the law steps every 10th period; a rate that does not divide is refused."""
    scen = Scenario.load(None, {"duration_s": 1.0, "control_rate_hz": 1000.0, "state_rate_hz": 100.0})
    assert scen.state_every == 10
    log = run_episode(scen)
    state_periods = set(range(0, len(log.t), 10))
    q_changes = set(np.flatnonzero(np.any(np.diff(log.q, axis=0) != 0.0, axis=1)) + 1)
    tau_changes = set(np.flatnonzero(np.any(np.diff(log.tau, axis=0) != 0.0, axis=1)) + 1)
    assert q_changes <= state_periods and tau_changes <= state_periods  # new states only, the torque held between
    assert len(tau_changes) > 0.9 * len(state_periods)
    assert set(log.supervisor) == {"ACTIVE"}
    assert Scenario.load(None, {"control_rate_hz": 1000.0, "state_rate_hz": 1000.0}).state_every == 1
    with pytest.raises(ConfigError, match="divisor"):
        _ = Scenario.load(None, {"control_rate_hz": 1000.0, "state_rate_hz": 300.0}).state_every
    with pytest.raises(ConfigError, match="divisor"):
        _ = Scenario.load(None, {"control_rate_hz": 100.0, "state_rate_hz": 200.0}).state_every
