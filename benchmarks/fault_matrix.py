"""Every fault of issue 8 against the real-time demo (sim + controller over DDS), one run each; prints a table.

    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID=57 .venv/bin/python benchmarks/fault_matrix.py [--out DIR]

For each fault: the demo's sim and controller in real time (controller on sim time), the fault
injected at t = 2 s of the trajectory by the runner, the run recorded. From the recording only
(read with ``mcap`` + ``mcap_ros2``, not with this package's reader):

* detected after [ms]: first supervisor change (HOLD) or first log line naming the fault;
* peak |τ| in the 1.5 s after the fault ends (a stall: after SIGCONT; a restart: after the new sim);
* worst |e| = |q_traj − q_true| after 1.5 s of trajectory time, and in its last 0.5 s;
* the supervisor path, and the controller's warning/error lines.

No pass/fail: the numbers are printed (and go into the README's fault table).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from baxter_dac.faultcheck import analyse
from baxter_dac.runner import Runner
from baxter_dac.scenario import Scenario

FAULTS = [
    ("none", {}),
    ("future_stamp", {"kind": "future_stamp", "at_s": 2.0, "repeat": 3}),
    ("stall 0.5 s", {"kind": "stall", "at_s": 2.0, "duration_s": 0.5}),
    ("sim_restart", {"kind": "sim_restart", "at_s": 2.0}),
    ("flood 4 s", {"kind": "flood", "at_s": 2.0}),
    ("negative /clock", {"kind": "negative_clock", "at_s": 2.0}),
]


def main(argv: list[str] | None = None) -> int:
    """Run every fault once and print the table."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="runs/fault_matrix")
    ap.add_argument("--only", nargs="*", default=None, help="fault names to run")
    ap.add_argument("--scenario", default=None, help="scenario file (default: the default scenario)")
    ap.add_argument("--motion", default=None, help="trajectory.motion override (e.g. pick_place_compact)")
    ap.add_argument("--settle-s", type=float, default=3.0,
                    help="seconds at the final point after the motion (as test_faults: time to settle after a "
                         "late fault before the last 0.5 s are judged)")
    args = ap.parse_args(argv)
    overrides = {"trajectory.motion": args.motion} if args.motion else {}
    scen = Scenario.load(args.scenario, overrides)
    if args.settle_s > 0:
        scen = Scenario.load(args.scenario, {**overrides, "duration_s": scen.trajectory().end_time + args.settle_s})
    print(f"scenario {scen.name}, motion {scen['trajectory.motion']}", file=sys.stderr)
    rows = []
    for name, fault in FAULTS:
        if args.only and name.split()[0] not in args.only:
            continue
        out = Path(args.out) / name.split()[0]
        runner = Runner(scen, "realtime", out, faults=[fault] if fault else [])
        t0 = time.monotonic()
        try:
            runner.run(progress=False)
            ok = "yes"
        except Exception as exc:  # noqa: BLE001 - a failed run is a row of the table
            ok = f"no ({type(exc).__name__})"
        f = runner.faults[0] if runner.faults else {}
        r = analyse(out, scen, f, runner.injector) if (out / "run.mcap").exists() else {}
        rows.append((name, ok, r, time.monotonic() - t0))
        print(f"  {name}: done in {time.monotonic() - t0:.0f} s", file=sys.stderr, flush=True)
    print("| fault | demo completes | detected after | peak \\|τ\\| 1.5 s after (J1-4 / J5-7) [N·m] | "
          "max \\|τ\\|/limit | worst \\|e\\| after 1.5 s | \\|e\\| last 0.5 s | supervisor path | log lines |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, ok, r, _ in rows:
        if not r:
            print(f"| {name} | {ok} | | | | | | | |")
            continue
        det = "—" if r["detected_ms"] is None else f"{r['detected_ms']:.0f} ms"
        pk = r["peak_tau_after"]
        if r.get("flood_hz") and "flood" in name:
            name = f"{name} ({r['flood_hz'] / 1e3:.1f} kHz)"
        print(f"| {name} | {ok} | {det} | {pk[:4].max():.1f} / {pk[4:].max():.1f} | {r['max_tau_frac']:.2f} | "
              f"{r['worst_e']:.2f}° | {r['last_e']:.2f}° | {r['path']} | {r['log_lines']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
