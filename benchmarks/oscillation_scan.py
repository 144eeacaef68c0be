"""How often would the oscillation check hold on the bench? Every bench cell, detect-only.

Runs each (controller, scenario) cell of the default bench matrix (and table (d)'s detuned cells) offline with
the supervisor's oscillation check observing but not acting (its verdicts are collected, the episode is the
bench's), and prints the cells where it would have held, with the joint, the swings and the time; then the
largest swing count any joint reached in a window, per cell, against the threshold. A check that holds on a
cell the bench counts as tracking well is a false positive.

    .venv/bin/python benchmarks/oscillation_scan.py [--jobs 2] [--kinds dac pid ...]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from baxter_dac import bench, oscillation  # noqa: E402
from baxter_dac.oscillation import OscillationMonitor  # noqa: E402
from baxter_dac.params import ALL_PARAMS  # noqa: E402

SWING_FRACTION = float(ALL_PARAMS["supervisor.oscillation_swing_fraction"].default)
_OBSERVE = OscillationMonitor.observe  # the check itself (each cell's detect-only wrapper calls it)
GRID = [(f, w) for f in (1.0, 1.5, 2.0) for w in (0.1, 0.2)]  # other settings, counted on the same commands


def _cell(task: tuple[str, str]) -> tuple[str, str, list, int, dict | None]:
    """One cell with the check detect-only: (kind, scenario, verdicts, most swings in a window, summary)."""
    found: list = []
    most = [0]
    observe = _OBSERVE
    grid: dict[tuple[float, float], list] = {}  # (fraction, window) -> [monitor, most swings]

    def detect_only(self: OscillationMonitor, now: float, tau):  # noqa: ANN001, ANN202
        v = observe(self, now, tau)
        most[0] = max(most[0], max(len(t) for t in self._times))
        base = self.swing_nm / SWING_FRACTION
        for frac, win in GRID:
            entry = grid.setdefault((frac, win), [OscillationMonitor(frac * base, win, 1000), 0])
            observe(entry[0], now, tau)
            entry[1] = max(entry[1], max(len(t) for t in entry[0]._times))
        if v is not None:
            found.append((round(now, 3), v.joint + 1, v.swings, round(v.span_s, 3)))
            self.reset()  # count afresh, as the HOLD's reset would
        return None

    oscillation.OscillationMonitor.observe = detect_only
    cell = bench.run_cell(*task)
    return task[0], Path(task[1]).stem, found, most[0], cell["summary"], {k: v[1] for k, v in grid.items()}


def main() -> int:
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
    with mp.get_context("fork").Pool(args.jobs) as pool:
        rows = pool.map(_cell, tasks, chunksize=1)
    held = [r for r in rows if r[2]]
    print(f"{len(rows)} cells; the check would hold in {len(held)}")
    for kind, scen, found, _most, summ, _g in held:
        err = None if summ is None else round(summ["max_abs_error_after_1_5s_deg"], 3)
        div = None if summ is None else summ["diverged"]
        print(f"  {kind:28s} {scen:32s} worst |e| {err}° diverged {div}: {found[:4]}{' ...' if len(found) > 4 else ''}")
    near = [r for r in rows if not r[2] and r[3] >= 2]
    print(f"cells within two swings of the threshold (most swings of one joint in a window >= 2): {len(near)}")
    for kind, scen, _found, most, summ, _g in sorted(near, key=lambda r: -r[3]):
        err = None if summ is None else round(summ["max_abs_error_after_1_5s_deg"], 3)
        div = None if summ is None else summ["diverged"]
        print(f"  {most}  {kind:28s} {scen:32s} worst |e| {err}°, diverged {div}")
    hist: dict[int, int] = {}
    for r in rows:
        hist[r[3]] = hist.get(r[3], 0) + 1
    print("most swings of one joint within the window, cells per count:", dict(sorted(hist.items())))
    for key in GRID:
        h2: dict[int, int] = {}
        for r in rows:
            h2[r[5][key]] = h2.get(r[5][key], 0) + 1
        print(f"  swing fraction {key[0]:g}, window {key[1]:g} s: cells per count {dict(sorted(h2.items()))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
