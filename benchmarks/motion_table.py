"""Measurement (not a test): the reference motions' per-joint ranges, and Table 2 re-measured on them.

For every named motion (baxter_dac.pick_and_place.MOTIONS): range (max − min) and peak speed of
each joint's reference. Then, on the paper scenario (scenario_paper_dac.yaml: 100 Hz, default
friction) with the default motion and the compact one: the Table 2 DAC and its eq. 23 PID, per
joint max|e| after 1.5 s, and the DAC's peak |k1| against δ and ρ. Prints Markdown tables.

Run: .venv/bin/python benchmarks/motion_table.py
"""

from __future__ import annotations

import numpy as np

from baxter_dac.assembly import make_controller
from baxter_dac.metrics import compute_metrics
from baxter_dac.pick_and_place import MOTIONS, joint_ranges_deg, motion_trajectory
from baxter_dac.scenario import Scenario
from baxter_dac.simulate import run_episode
from baxter_model.joints import JOINT_NAMES

SHORT = [n.removeprefix("right_").upper() for n in JOINT_NAMES]


def main() -> None:
    """Print the tables."""
    print("| motion | duration [s] | " + " | ".join(SHORT) + " | peak speed [rad/s] (joint) |")
    print("|---|---|" + "---|" * 7 + "---|")
    for name in MOTIONS:
        t = motion_trajectory(name)
        ts = np.linspace(t.start_time, t.end_time, 2001)
        qd = np.array([t.sample(x)[1] for x in ts])
        peak = np.max(np.abs(qd), axis=0)
        j = int(np.argmax(peak))
        print(f"| {name} | {t.end_time:g} | " + " | ".join(f"{r:.1f}°" for r in joint_ranges_deg(t))
              + f" | {peak[j]:.2f} ({SHORT[j]}) |")
    print()
    print("| motion | controller | " + " | ".join(SHORT) + " | worst |")
    print("|---|---|" + "---|" * 8)
    k1_rows = []
    for motion in ("pick_place_wide", "pick_place_compact"):
        scen = Scenario.load("scenario_paper_dac.yaml", {"trajectory.motion": motion})
        for kind, label in (("dac", "DAC, Table 2"), ("pid", "PID, eq. 23 of Table 2")):
            log = run_episode(scen, controller=make_controller(kind, scen))
            e = compute_metrics(log)["max_abs_error_after_1_5s_deg"]
            print(f"| {motion} | {label} | " + " | ".join(f"{x:.2f}°" for x in e) + f" | **{max(e):.2f}°** |")
            if kind == "dac":
                k1_rows.append((motion, np.max(np.abs(log.signals["k1"]), axis=0)))
    print()
    g = Scenario.load("scenario_paper_dac.yaml").dac_gains()
    print("| motion | " + " | ".join(SHORT) + " |")
    print("|---|" + "---|" * 7)
    for motion, k1 in k1_rows:
        print(f"| peak \\|k1\\| [N·m/rad], {motion} | " + " | ".join(f"{x:.1f}" for x in k1) + " |")
    print("| δ (Table 2) | " + " | ".join(f"{x:g}" for x in g.delta) + " |")
    print("| ρ (Table 2) | " + " | ".join(f"{x:g}" for x in g.rho) + " |")


if __name__ == "__main__":
    main()
