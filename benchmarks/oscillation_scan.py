"""How often would the oscillation check hold on the bench? Every bench cell, with the check off, judged after.

Runs each (controller, scenario) cell of the default bench matrix (and table (d)'s detuned cells) offline with
``supervisor.oscillation_swings: 0`` (the episode as it was before the check), then feeds the commanded torques
of its log through :class:`~baxter_dac.oscillation.OscillationMonitor` at the default settings, and at one and
two swings fewer, and prints the cells where each would have held. A check that holds on a cell the bench
counts as tracking well, and whose torque does not chatter, is a false positive; cells that hold at one or two
swings fewer are the margin.

    .venv/bin/python benchmarks/oscillation_scan.py [--jobs 2] [--kinds dac pid ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from baxter_dac import bench  # noqa: E402
from baxter_dac.assembly import make_controller  # noqa: E402
from baxter_dac.executors import map_tasks  # noqa: E402
from baxter_dac.oscillation import OscillationMonitor  # noqa: E402
from baxter_dac.params import ALL_PARAMS  # noqa: E402
from baxter_dac.scenario import Scenario  # noqa: E402
from baxter_dac.simulate import run_episode  # noqa: E402

SWINGS = int(ALL_PARAMS["supervisor.oscillation_swings"].default)
WINDOW_S = float(ALL_PARAMS["supervisor.oscillation_window_s"].default)
FRACTION = float(ALL_PARAMS["supervisor.oscillation_swing_fraction"].default)


def first_hold(t: np.ndarray, tau: np.ndarray, swing_nm: np.ndarray, swings: int) -> tuple | None:
    """(time [s], joint 1-based, swings) of the first oscillation in the commands ``tau`` (n, 7), or None."""
    mon = OscillationMonitor(swing_nm, WINDOW_S, swings)
    for tk, row in zip(t, tau, strict=True):
        found = mon.observe(float(tk), row)
        if found is not None:
            return round(float(tk), 3), found.joint + 1, found.swings
    return None


def scan_cell(kind: str, scenario_file: str) -> tuple:
    """One cell with the check off: (kind, scenario, summary, first hold at SWINGS, SWINGS - 1, SWINGS - 2)."""
    scenario = Scenario.load(scenario_file, {"supervisor.oscillation_swings": 0})
    log = run_episode(scenario, controller=make_controller(kind, scenario))
    swing_nm = FRACTION * np.asarray(scenario["controller.torque_limits"], dtype=float)
    held = [first_hold(log.t, log.tau, swing_nm, n) for n in (SWINGS, SWINGS - 1, SWINGS - 2)]
    err = float(np.degrees(np.abs(log.q_r - log.q_true)[log.t >= 1.5]).max()) if (log.t >= 1.5).any() else None
    return kind, Path(scenario_file).stem, err, *held


def main() -> int:
    """Scan the bench's cells and print where the check holds, and where one or two swings fewer would."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--kinds", nargs="*", default=None)
    args = ap.parse_args()
    kinds = args.kinds or list(bench.matrix_kinds())
    files = bench.default_scenarios()
    tasks = [(k, str(f)) for f in files for k in kinds]
    if not args.kinds:
        tasks += [(k, str(f)) for f in files if bench.scenario_set(f) in ("train", "heldout")
                  for k in bench.detuned_kinds()]
    rows = map_tasks(scan_cell, tasks, jobs=args.jobs)
    print(f"{len(rows)} cells; swing {FRACTION:g} × the torque limit, window {WINDOW_S:g} s")
    for i, n in enumerate((SWINGS, SWINGS - 1, SWINGS - 2)):
        hit = [r for r in rows if r[3 + i] is not None]
        print(f"{n} swings{' (the default)' if n == SWINGS else ''}: holds in {len(hit)} cells")
        for kind, scen, err, *held in hit:
            if i == 0 or held[i - 1] is None:  # each cell once, at the most swings that hold it
                e = "diverged" if err is None or not np.isfinite(err) else f"{err:.3f}°"
                print(f"  {kind:28s} {scen:34s} worst |e| after 1.5 s {e}; first at {held[i]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
