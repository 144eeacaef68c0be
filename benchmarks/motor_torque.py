"""Measurement (not a test): the motor torque the simulated robot produces in an offline run.

Runs ``run_episode`` (the same as ``baxter-dac simulate``) on each scenario and reports, next to
the tracking metrics, the peak |τ_motor| per joint (``ArmSimulator.tau_applied``: command plus
gravity compensation, as clamped by the actuator limit) and the share of physics steps in which
the total motor torque was clamped (``ArmSimulator.saturated_steps``).

Run: .venv/bin/python benchmarks/motor_torque.py [--motor-limits 50 50 50 50 15 15 15] [SCENARIO.yaml ...]
(default: the paper scenario and config/scenario_payload_1kg.yaml, with the scenario's ``motor_limits``)
"""

from __future__ import annotations

import argparse

import numpy as np

from baxter_dac.metrics import compute_metrics
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_model.paths import config_dir
from baxter_sim.build import build_simulator


def measure(path: str | None, overrides: dict | None = None) -> dict:
    """Metrics and motor-torque peaks of one offline run of the scenario at ``path`` (None: default)."""
    scen = Scenario.load(path, overrides or {})
    sim = build_simulator(scen)
    peak = np.zeros(7)
    steps = 0
    step = sim.physics_step

    def recording_step() -> None:
        nonlocal steps
        step()
        steps += 1
        np.maximum(peak, np.abs(sim.tau_applied), out=peak)

    sim.physics_step = recording_step
    log = run_episode(scen, simulator=sim)
    m = compute_metrics(log)
    return {"peak": peak, "sat_share": getattr(sim, "saturated_steps", 0) / max(steps, 1), "metrics": m}


def main() -> None:
    """Print one block per scenario."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--motor-limits", type=float, nargs=7, help="override motor_limits [N·m] (7 values)")
    a = ap.parse_args()
    overrides = {"motor_limits": a.motor_limits} if a.motor_limits else {}
    paths = a.scenarios or [None, str(config_dir() / "scenario_payload_1kg.yaml")]
    for path in paths:
        r = measure(path, overrides)
        m = r["metrics"]
        print(f"== {path or 'default (paper) scenario'}  motor_limits {overrides.get('motor_limits', 'default')}")
        print("  peak |tau_motor| [N·m]:", " ".join(f"{v:6.2f}" for v in r["peak"]))
        print(f"  physics steps with the total clamped: {100 * r['sat_share']:.2f} %")
        print("  max |e| after 1.5 s [deg]:", " ".join(f"{v:6.3f}" for v in m["max_abs_error_after_1_5s_deg"]))
        print("  RMS e [deg]:            ", " ".join(f"{v:6.3f}" for v in m["rms_error_deg"]))
        print(f"  diverged: {m['diverged']}")


if __name__ == "__main__":
    main()
