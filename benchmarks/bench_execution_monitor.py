"""Benchmark (not a test): the torque-execution check's false-alarm margin and its detection of the bridge's conversion.

For every controller kind and every bench, training and held-out scenario (offline, the same loop core
as the node): the smallest fit ratio the monitor computed (how close a torque run came to looking like a
velocity-mode robot; the check fires below ``VELOCITY_FIT_RATIO``) and whether any run was held for it.
Then, with the scenario parameter ``bridge_safe_cmd`` (torques executed as velocities, as baxter_bridge's
default build does): the time from the first torque command to the HOLD and how far the arm moved by then.

Run: .venv/bin/python benchmarks/bench_execution_monitor.py [--kinds dac pid ...] [--scenarios a.yaml ...]
"""

from __future__ import annotations

import argparse

import numpy as np

import baxter_dac.simulate as simulate
from baxter_dac.assembly import ALL_KINDS, make_controller
from baxter_dac.bench import default_scenarios
from baxter_dac.execution_monitor import VELOCITY_FIT_RATIO
from baxter_dac.loop import TrackingLoop
from baxter_dac.scenario import Scenario

_loops: list[TrackingLoop] = []


class _Recording(TrackingLoop):
    """The loop, remembered so its monitor can be read after the episode."""

    def __init__(self, *a: object, **k: object) -> None:
        super().__init__(*a, **k)
        _loops.append(self)


def episode(kind: str, path: str, **over: object) -> tuple[simulate.RunLog, TrackingLoop]:
    """One offline episode of ``kind`` on ``path`` and its loop."""
    scen = Scenario.load(path, over)
    _loops.clear()
    log = simulate.run_episode(scen, controller=make_controller(kind, scen), stop_on_divergence=False)
    return log, _loops[-1]


def main() -> None:
    """Print the margin table and the detection table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", nargs="*", default=[k for k in ALL_KINDS if "model_error" not in k])
    ap.add_argument("--scenarios", nargs="*", default=[str(p) for p in default_scenarios()])
    args = ap.parse_args()
    simulate.TrackingLoop = _Recording  # the episode's loop, kept (the module's own name is rebound)
    print(f"false alarms: the smallest fit ratio judged in each torque run (the check fires below "
          f"{VELOCITY_FIT_RATIO:g}; '-': never judged)")
    print("| scenario | " + " | ".join(args.kinds) + " |")
    print("|---|" + "---|" * len(args.kinds))
    worst = np.inf
    alarms = 0
    for path in args.scenarios:
        cells = []
        for kind in args.kinds:
            try:
                log, loop = episode(kind, path)
            except Exception as exc:  # noqa: BLE001 - a kind a scenario cannot build (a missing gains file)
                cells.append(f"n/a ({type(exc).__name__})")
                continue
            m = loop.execution.min_fit_ratio
            held = "execution" in loop.inhibited
            alarms += held
            worst = min(worst, m)
            cells.append(("-" if not np.isfinite(m) else f"{m:.2f}") + (" HOLD" if held else ""))
        name = path.rsplit("/", 1)[-1].removesuffix(".yaml")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nsmallest fit ratio over every torque run: {worst:.3f} (threshold {VELOCITY_FIT_RATIO:g}); runs held "
          f"by the check: {alarms}\n")
    print("bridge_safe_cmd (torques executed as velocities): time to HOLD and motion before it")
    print("| scenario | controller | time to HOLD [s] | max |q - q0| before [deg] |")
    print("|---|---|---|---|")
    for path in [p for p in args.scenarios if "bench_fast" not in p][:4]:
        for kind in args.kinds[:3]:
            log, loop = episode(kind, path, bridge_safe_cmd=True)
            sup = np.asarray(log.supervisor)
            torque = np.flatnonzero(sup == "ACTIVE")
            hold = np.flatnonzero(sup == "HOLD")
            if not torque.size or not hold.size:
                print(f"| {path.rsplit('/', 1)[-1]} | {kind} | not held | |")
                continue
            k0, k1 = torque[0], hold[hold > torque[0]][0]
            moved = np.degrees(np.max(np.abs(log.q_true[k0:k1 + 1] - log.q_true[k0])))
            why = "execution" in loop.inhibited
            print(f"| {path.rsplit('/', 1)[-1]} | {kind} | {log.t[k1] - log.t[k0]:.3f}"
                  f"{'' if why else ' (other reason)'} | {moved:.2f} |", flush=True)


if __name__ == "__main__":
    main()
